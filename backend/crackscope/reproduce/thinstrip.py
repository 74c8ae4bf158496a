"""The thin-strip answer: nu for both definitions of the scaling regime at d/L = 1/100 ...
1/1e8 (exact steady solver), with the master curve and its small-speed law.

Sliding window: seven G/G0 log-spaced from 3 G_lb to 0.5, the central three (the
paper's rule, ``beyond`` uses the same tasks); its top point slides towards G -> 0 as
(d/L)^(1/3).  Fixed window: seven G/G0 log-spaced from 0.02 to 0.2 (``scaling.FIXED_WINDOW``).
The master curve is the wide strip's (L/d = 1e12: independent of L/d once c L/d >~ 100),
with G/G0 = A0 c - B c^1.5: A0 = (1 + sqrt 2)/2 derived (docs/steady.md), B fitted.
"""

from __future__ import annotations

import math

import numpy as np

from ..scaling import (FIXED_WINDOW, WIDE_STRIP_A0, WIDE_STRIP_B, fixed_exponent, fixed_G,
                       wide_strip_fixed_nu, wide_strip_nu)
from ..wiener_hopf import static_tip_strain

#: The master curve: the exact solver at L/d = 1e12 over these c = V eta/(k d).
MASTER = {"n": 10**12, "c": [float(f"{c:.6g}") for c in np.geomspace(1e-6, 1.0, 13)]}


def _ns(ctx) -> tuple:
    return ctx.plan.thin_strip_n


def _fixed_ns(ctx) -> list:
    """The L/d whose lower bound lies below the fixed window."""
    return [n for n in _ns(ctx) if fixed_G()[0] > static_tip_strain(n) ** -2]


def tasks(ctx):
    return ([("exponent", {"n": n}) for n in _ns(ctx)]
            + [("steady_G", {"n": n, "G": fixed_G()}) for n in _fixed_ns(ctx)]
            + [("steady_curve", MASTER)])


def build(ctx):
    rows = []
    law_fixed = wide_strip_fixed_nu()
    for n in _ns(ctx):
        sliding = ctx.task("exponent", {"n": n})
        fixed = (fixed_exponent(n, ctx.task("steady_G", {"n": n, "G": fixed_G()})["c"])
                 if n in _fixed_ns(ctx) else fixed_exponent(n, [math.nan] * len(fixed_G())))
        rows.append({"L_over_d": n, "G_lb": sliding["G_lb"],
                     "sliding_top_G": sliding["G_over_G0"][4],
                     "nu_sliding": sliding["nu"], "nu_sliding_all7": sliding["nu_all"],
                     "nu_sliding_law": wide_strip_nu(n),
                     "nu_fixed": fixed["nu"], "nu_fixed_all7": fixed["nu_all"],
                     "nu_fixed_ends": fixed["nu_ends"]})
    master = ctx.task("steady_curve", MASTER)
    c = np.array(master["c"])
    law = WIDE_STRIP_A0 * c - WIDE_STRIP_B * c**1.5
    numbers = {"rows": rows, "fixed_window": list(FIXED_WINDOW),
               "law": {"A0": WIDE_STRIP_A0, "A0_form": "(1 + sqrt 2)/2: derived (the plateau's "
                       "1/2 times the lattice's k1 = 1 + sqrt 2), measured to 1e-10", "B": WIDE_STRIP_B, "B_form": "fitted at L/d = 1e12"},
               "law_nu_fixed": law_fixed, "master": {**master, "law_G_over_G0": law.tolist()},
               "paper_fits": "sliding: the paper's three central points of its scaling "
                             "regime d/L << G/G0 << 1, whose ends move with d/L",
               "markdown": markdown(rows, law_fixed)}
    return [_figure(rows, master, law)], numbers


def _f(v, digits=4) -> str:
    return "–" if v is None or not math.isfinite(v) else f"{v:.{digits}f}"


def markdown(rows, law_fixed) -> str:
    out = ["| L/d | G_lb | sliding: top of central 3 | ν sliding (central 3) | ν sliding (all 7) | "
           "ν sliding, two-term law | ν fixed 0.02–0.2 (central 3) | (all 7) | (end points) |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['L_over_d']:g} | {r['G_lb']:.4g} | {r['sliding_top_G']:.4g} | "
                   f"{_f(r['nu_sliding'])} | {_f(r['nu_sliding_all7'])} | "
                   f"{_f(r['nu_sliding_law'])} | {_f(r['nu_fixed'])} | "
                   f"{_f(r['nu_fixed_all7'])} | {_f(r['nu_fixed_ends'])} |")
    out.append(f"| two-term law G/G0 = {WIDE_STRIP_A0:.4f} c − {WIDE_STRIP_B:.4f} c^1.5 | – | – "
               f"| – | – | → 1 | {_f(law_fixed['nu'])} | {_f(law_fixed['nu_all'])} | "
               f"{_f(law_fixed['nu_ends'])} |")
    return "\n".join(out)


def _figure(rows, master, law) -> dict:
    x = [1 / r["L_over_d"] for r in rows]

    def series(key, name):
        pts = [(xi, r[key]) for xi, r in zip(x, rows) if r[key] is not None]
        return {"name": name, "x": [p[0] for p in pts], "y": [p[1] for p in pts],
                "mode": "markers"}
    return {"id": "thin_strip", "title": "The thin-strip answer: nu by both windows, the "
                                         "master curve",
            "panels": [{"title": "nu against d/L", "xlabel": "d/L", "ylabel": "nu",
                        "xlog": True,
                        "series": [series("nu_sliding", "sliding 3 G_lb..0.5, central 3"),
                                   series("nu_fixed", "fixed 0.02..0.2, central 3"),
                                   series("nu_fixed_ends", "fixed 0.02..0.2, end points")],
                        "hlines": [{"y": 1.0, "name": "nu = 1"}]},
                       {"title": "master curve (L/d = 1e12) and its small-speed law",
                        "xlabel": "V/V0", "ylabel": "G/G0", "xlog": True, "ylog": True,
                        "series": [{"name": "exact", "x": master["c"],
                                    "y": master["G_over_G0"], "mode": "markers"},
                                   {"name": "1.2071 c - 0.9946 c^1.5",
                                    "x": [c for c, g in zip(master["c"], law) if g > 0],
                                    "y": [float(g) for g in law if g > 0],
                                    "mode": "lines"}]}],
            "caption": ("Sliding window: seven G/G0 from 3 G_lb to 0.5, its top point "
                        "moving to G -> 0 as (d/L)^1/3: nu -> 1, the master curve's slope "
                        "at V -> 0. Fixed window G/G0 = 0.02-0.2: nu settles at the master "
                        "curve's slope there, above 1. The paper's fits are the sliding kind.")}
