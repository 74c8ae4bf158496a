"""Cost of the exact steady solver: one point against L/d and V, and the CLI's
12-point curve, with the quadrature's own accuracy beside it.

    .venv/bin/python benchmarks/steady_cost.py [--n 100 10000 100000 1000000] [--c 1 1e-3 1e-6 1e-9]

For each L/d: the first point (fills the cached panels of the period average),
then each c (panels cached), with the kernel evaluations that check_cost counts
and the relative change of S when every mesh is refined (the solver states 1e-9).
"""

from __future__ import annotations

import argparse
import sys
import time

from crackscope import wiener_hopf as wh
from crackscope.steady import curve_G, steady_curve

FINE = wh.Quadrature(periods=256).refined()


def _timed(f, *a):
    t0 = time.perf_counter()
    out = f(*a)
    return out, time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, nargs="+", default=[100, 10**4, 10**5, 10**6])
    ap.add_argument("--c", type=float, nargs="+", default=[1.0, 1e-3, 1e-6, 1e-9])
    ap.add_argument("--curve-n", type=int, default=10**5)
    a = ap.parse_args(argv)
    print("| L/d | V eta/(k d) | first point s | cached point s | kernel evaluations | refined - default |")
    print("|---|---|---|---|---|---|")
    for n in a.n:
        wh._averaged.cache_clear()
        for c in a.c:
            S, first = _timed(wh.steady_tip_strain, c, n)
            _, again = _timed(wh.steady_tip_strain, c, n)
            ref = wh.steady_tip_strain(c, n, FINE)
            print(f"| {n} | {c:g} | {first:.3f} | {again:.4f} | {wh.kernel_evaluations(c, n)} |"
                  f" {S / ref - 1:.1e} |", flush=True)
    wh._averaged.cache_clear()
    res, wall = _timed(lambda: steady_curve(a.curve_n, G_over_G0=curve_G(a.curve_n)))
    print(f"\n12-point curve at L/d = {a.curve_n} (cold cache): {wall:.1f} s wall,"
          f" G/G0 {res[0].G_over_G0:.4g} .. {res[-1].G_over_G0:.4g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
