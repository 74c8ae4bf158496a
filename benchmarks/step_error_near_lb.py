"""One run's step error near a thin strip's lower bound against the rule C = max(1/2, 2 e b):
single fixed-step runs at L/d = 11 (W = 8 L, a0 = 2 L) against the exact steady solver,
error/(V dt/d) at two steps, the elasticity e and b of the upwind grid (docs/accuracy.md).

    python benchmarks/step_error_near_lb.py [--L 11] [--ratios 0.4525,0.453,...]
"""

from __future__ import annotations

import argparse
import math

from crackscope.accuracy import PRESETS
from crackscope.accuracy_table import strip
from crackscope.run import run_point
from crackscope.steady import steady_for_G, steady_point, tip_strain_wh
from crackscope.steperror import elasticity, step_error_per_site

SINGLE = PRESETS["standard"].with_(extrapolate=False, sites_per_step=None, steady_tol=0.001,
                                   V_bound=math.inf)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--L", type=float, default=11.0)
    ap.add_argument("--ratios", default="0.4525,0.453,0.455,0.46,0.5,0.7,0.9")
    a = ap.parse_args()
    print("eps0/eps_c  c       e       b(M=16)  2eb    C      error/(V dt/d) at dt_frac 0.5, 0.25")
    for ratio in map(float, a.ratios.split(",")):
        p = strip(a.L, ratio)
        ref = steady_for_G(p, p.G_over_G0)
        grid = steady_point(p.n, ref.c, M=8, levels=2, method="grid")  # V in d k/eta
        b = 16 * math.log(tip_strain_wh(ref.c, p.n) / grid.S_by_M[-1])
        e = elasticity(p)
        per_site = []
        for dt_frac in (0.5, 0.25):
            r = run_point(p, SINGLE, dt_frac=dt_frac)
            per_site.append((r.V / ref.V - 1) / r.sites_per_step)
        print(f"{ratio:<11g} {ref.c:<7.3g} {e:<7.3g} {b:<8.3g} {2 * e * b:<6.3g} "
              f"{step_error_per_site(p):<6.3g} {per_site[0]:+.3f}, {per_site[1]:+.3f}", flush=True)


if __name__ == "__main__":
    main()
