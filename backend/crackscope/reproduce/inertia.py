"""Beyond the paper: bead mass m (Effects(mass=m)). Does V saturate at the wave speed
V_s = d sqrt(k/m), cutting off the upper jump (Sec. 5.2)?"""

from __future__ import annotations

import math

from .common import fmt_series
from .plan import strip


def _payloads(pl):
    return [("point", {"params": strip(pl.inertia_L, eps0=0.35 * g ** 0.5).model_dump(),
                       "accuracy": "standard", "mass": m})
            for m in pl.inertia_mass for g in pl.inertia_G]


def _ref(pl):
    return ("steady_G", {"n": int(pl.inertia_L), "G": list(pl.inertia_G)})


def tasks(ctx):
    return _payloads(ctx.plan) + [_ref(ctx.plan)]


def build(ctx):
    pl = ctx.plan
    res = iter(ctx.tasks(_payloads(pl)))
    ref = ctx.tasks([_ref(pl)])[0]
    p = strip(pl.inertia_L)
    rows, series, hl = [], [], []
    for m in pl.inertia_mass:
        vs = p.d * math.sqrt(p.k / m)
        pts = []
        for g, c in zip(pl.inertia_G, ref["c"]):
            r = next(res)
            V = r["V"] if isinstance(r["V"], (int, float)) else math.nan
            pts.append({"mass": m, "G_over_G0": g, "V": V, "V_over_Vs": V / vs,
                        "V_over_V0": V / p.V0, "V_over_V0_massless": c * p.d,
                        "V_massless_over_Vs": c * p.k * p.d / p.eta / vs,
                        "stop_reason": r["stop_reason"], "breaks_shear": r["breaks_shear"]})
        rows += pts
        series.append(fmt_series(f"m = {m:g} (time stepping)", pl.inertia_G,
                                 [x["V_over_V0"] for x in pts]))
        hl.append({"y": vs / p.V0, "name": f"V_s, m = {m:g}"})
    series.append(fmt_series("m = 0 (exact steady solver)", pl.inertia_G,
                             [c * p.d for c in ref["c"]], "lines"))
    fig = {"id": "inertia", "title": "Beyond the paper: inertia",
           "panels": [{"title": f"V/V0 vs G/G0, L/d = {int(pl.inertia_L)}", "xlabel": "G/G0",
                       "ylabel": "V/V0", "ylog": True, "series": series, "hlines": hl}],
           "caption": ("Dotted: the long-wave speed V_s = d sqrt(k/m) of each mass. Without "
                       "mass V/V0 diverges as (2/(1 - G/G0))^1/2; with mass the upper jump is "
                       "much weaker, but V passes V_s and still grows as G/G0 -> 1.")}
    cross = {}
    for m in pl.inertia_mass:
        pts = [x for x in rows if x["mass"] == m]
        above = [x["G_over_G0"] for x in pts if x["V_over_Vs"] >= 1]
        cross[f"{m:g}"] = {"first_G_over_G0_with_V_above_Vs": min(above) if above else None,
                           "V_over_Vs_at_max_G": pts[-1]["V_over_Vs"],
                           "massless_V_over_Vs_at_max_G": pts[-1]["V_massless_over_Vs"]}
    return [fig], {"masses": list(pl.inertia_mass), "L_over_d": int(pl.inertia_L),
                   "points": rows, "summary": cross}
