"""The steady V-G master curve at d/L = 1/100 .. 1/1600 from the exact
travelling-wave solver (crackscope.steady, Wiener-Hopf quadrature).

    .venv/bin/python benchmarks/steady_curve.py [--n 100 200 400 800 1600] [--points 7]

Scaling regime (our definition): 3 G_lb < G/G0 < 0.5, with G_lb the exact
V -> 0 limit (the static threshold (sigma0/sigma_M)^2 of a semi-infinite
crack).  ``--points`` G/G0 values are spaced evenly in log G across it; the
exponent nu is the least-squares slope of log V vs log G through the central
three, as the paper does.  V/V0 = V tau / d (= V eta/(k d) for d = 1).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from crackscope.static import semi_infinite_tip_strain
from crackscope.steady import steady_for_G, steady_point


def curve(n: int, points: int, extra_c=(1e-3, 1e-2, 1e-1, 1.0, 10.0)) -> dict:
    t0 = time.perf_counter()
    lb = semi_infinite_tip_strain(n) ** -2
    Gs = np.geomspace(3 * lb, 0.5, points)
    res = [steady_for_G(n, float(G)) for G in Gs]
    V = np.array([r.V_over_V0 for r in res])
    mid = slice(points // 2 - 1, points // 2 + 2)
    nu = np.polyfit(np.log(Gs[mid]), np.log(V[mid]), 1)[0]
    nu_all = np.polyfit(np.log(Gs), np.log(V), 1)[0]
    more = [steady_point(n, c, method="wh") for c in extra_c]
    return dict(n=n, lb=lb, G=Gs, V=V, nu=nu, nu_all=nu_all, more=more,
                wall=time.perf_counter() - t0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, nargs="+", default=[100, 200, 400, 800, 1600])
    ap.add_argument("--points", type=int, default=7)
    a = ap.parse_args(argv)
    rows = []
    for n in a.n:
        r = curve(n, a.points)
        rows.append(r)
        print(f"\nd/L = 1/{n}: V->0 limit G/G0 = {r['lb']:.6g} (k1 = {r['lb'] * n:.4f}),"
              f" regime {3 * r['lb']:.4g} < G/G0 < 0.5, wall {r['wall']:.1f} s")
        print("   G/G0        V/V0")
        for G, V in zip(r["G"], r["V"]):
            print(f"   {G:.5g}   {V:.6g}")
        print("   (at fixed V/V0: " + ", ".join(
            f"{m.V_over_V0:g} -> {m.G_over_G0:.6g}" for m in r["more"]) + ")")
    print("\n| d/L | V->0 limit G/G0 | k1 = limit*L/d | nu (central 3) | nu (all points) | wall s |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| 1/{r['n']} | {r['lb']:.5g} | {r['lb'] * r['n']:.4f} | {r['nu']:.4f} |"
              f" {r['nu_all']:.4f} | {r['wall']:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
