"""Fig. 5: the static maximum tip stress sigma_M/sigma0 against L/d; slope and k2."""

from __future__ import annotations

import math

import numpy as np

from .common import exact_task, fmt_series
from .plan import strip

PAPER_K2 = 0.64


def tasks(ctx):
    pl = ctx.plan
    return ([("static", {"params": strip(float(n)).model_dump()}) for n in pl.static_n]
            + [exact_task(n) for n in pl.exact_n])


def build(ctx):
    pl = ctx.plan
    sparse = ctx.tasks([t for t in tasks(ctx) if t[0] == "static"])
    exact = ctx.tasks([exact_task(n) for n in pl.exact_n])
    n = np.array([r["L_over_d"] for r in sparse], float)
    s = np.array([r["sigma_M_over_sigma0"] for r in sparse])
    fit = n >= 20
    slope, icpt = np.polyfit(np.log(n[fit]), np.log(s[fit]), 1)
    k2 = float(math.exp(np.mean(np.log(s[fit] / np.sqrt(n[fit])))))  # slope fixed at 1/2
    ne = np.array([r["L_over_d"] for r in exact], float)
    se = np.array([r["sigma_M_over_sigma0"] for r in exact])
    big = ne >= 20
    slope_e = float(np.polyfit(np.log(ne[big]), np.log(se[big]), 1)[0]) if big.sum() > 1 else None
    xs = np.geomspace(min(ne.min(), n.min()), max(ne.max(), n.max()), 20)
    fig = {"id": "fig5", "title": "Fig. 5: static maximum tip stress",
           "caption": ("sigma_M/sigma0 of the initial crack in equilibrium: finite lattices "
                       "(W = 8L, a0 = 2L, sparse solve) and the exact semi-infinite value; "
                       f"line: k2 (L/d)^1/2 with our k2 = {k2:.4f} (paper: 0.64)."),
           "panels": [{"title": "sigma_M/sigma0 vs L/d", "xlabel": "L/d",
                       "ylabel": "sigma_M/sigma0", "xlog": True, "ylog": True,
                       "series": [fmt_series("lattice (sparse solve)", n, s),
                                  fmt_series("exact semi-infinite", ne, se),
                                  fmt_series(f"{k2:.3f} (L/d)^1/2", xs, k2 * np.sqrt(xs),
                                             "lines"),
                                  fmt_series("paper 0.64 (L/d)^1/2", xs, PAPER_K2 * np.sqrt(xs),
                                             "lines", dash=True)]}]}
    k2_at = {int(r["L_over_d"]): r["k2"] for r in exact}
    nums = {"k2": k2, "slope": float(slope), "slope_exact": slope_e,
            "k2_exact_by_L_over_d": k2_at,
            "sparse": [{"L_over_d": int(a), "sigma_M_over_sigma0": float(b)} for a, b in zip(n, s)],
            "fit": "k2: geometric mean of (sigma_M/sigma0)/(L/d)^1/2 over the sparse solves "
                   "with L/d >= 20 (the paper's dashed line, slope fixed at 1/2); slope: "
                   "free least-squares fit over the same points"}
    return [fig], nums
