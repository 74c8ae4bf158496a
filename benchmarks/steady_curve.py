"""The exponent nu of the steady V-G curve against d/L, from the exact travelling-wave
solver (crackscope.steady, Wiener-Hopf quadrature), and the fits of nu - 1.

    .venv/bin/python benchmarks/steady_curve.py [--n 100 200 400 ... 100000000]

Scaling regime (our definition): 3 G_lb < G/G0 < 0.5, with G_lb the exact V -> 0
limit; seven G/G0 log-spaced across it; nu = least-squares slope of log V vs log G
through the central three (the paper's rule) and through all seven (crackscope.scaling).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from crackscope.scaling import exponent, fit_nu_minus_1, wide_strip_nu

DEFAULT_N = [100, 200, 400, 800, 1600, 3200, 10**4, 31623, 10**5, 10**6, 10**7, 10**8]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, nargs="+", default=DEFAULT_N)
    a = ap.parse_args(argv)
    rows = []
    print("| d/L | k1 = G_lb L/d | nu (central 3) | nu (all 7) | wide-strip law (central 3) | wall s |")
    print("|---|---|---|---|---|---|")
    for n in a.n:
        t0 = time.perf_counter()
        r = exponent(n)
        rows.append(r)
        print(f"| 1/{n} | {r['k1']:.6f} | {r['nu']:.5f} | {r['nu_all']:.5f} |"
              f" {wide_strip_nu(n):.5f} | {time.perf_counter() - t0:.1f} |", flush=True)
    ns = [r["L_over_d"] for r in rows]
    for rule, key in (("central 3", "nu"), ("all 7", "nu_all")):
        if len(ns) >= 4:
            print(f"\nfits of nu - 1 ({rule}):", json.dumps(fit_nu_minus_1(ns, [r[key] for r in rows])))
    return 0


if __name__ == "__main__":
    sys.exit(main())
