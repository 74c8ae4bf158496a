"""Fig. 2: the crack-tip opening just before and just after a tip break."""

from __future__ import annotations

import numpy as np

from .common import fmt_series
from .plan import strip


def _payloads(pl):
    return [("shape", {"params": strip(pl.L, eps0=e).model_dump(), "accuracy": "standard",
                       "advance": max(8, int(a * pl.n)), "span": max(40, pl.n // 2),
                       "after_frac": 0.25, "rev": 2})
            for e, a in zip(pl.fig2_eps0, pl.fig2_advance_L)]


def tasks(ctx):
    return _payloads(ctx.plan)


def sharpness(cols, opening) -> dict:
    """Opening behind the tip: exponent a of opening ~ r^a over r = 2..20 sites behind the
    broken bond (1/2: parabolic), the opening 20 sites behind, and how many sites behind
    the broken bond the opening first reaches 2 eps_c d (the sharpening), in eps_c d."""
    cols, op = np.asarray(cols), np.asarray(opening, float)
    r = -cols
    sel = (r >= 2) & (r <= 20) & np.isfinite(op) & (op > 0)
    a = float(np.polyfit(np.log(r[sel]), np.log(op[sel]), 1)[0]) if sel.sum() > 2 else None
    at20 = op[r == 20]
    wide = np.nonzero((r >= 0) & (op >= 2.0))[0]
    return {"exponent": a, "opening_20_behind": float(at20[0]) if len(at20) else None,
            "sites_to_2eps_c_d": int(r[wide].min()) if len(wide) else None}


def build(ctx):
    pl = ctx.plan
    res = ctx.tasks(_payloads(pl))
    panels, nums = [], []
    for e, r in zip(pl.fig2_eps0, res):
        panels.append({"title": f"eps0 = {e:g} (V = {r['V_local']:.3g})",
                       "xlabel": "i - i_b (columns)", "ylabel": "opening / (eps_c d)",
                       "series": [fmt_series("just before (break instant)", r["columns"],
                                             r["before"], "lines"),
                                  fmt_series(f"{r['after_frac']:g} T later", r["columns"],
                                             r["after"], "lines", dash=True)],
                       "hlines": [{"y": 1.0, "name": "eps_c d"}]})
        nums.append({"eps0": e, "V_local": r["V_local"], "period": r["period"],
                     **{f"before_{k}": v for k, v in sharpness(r["columns"], r["before"]).items()},
                     "opening_tip_before": r["before"][r["columns"].index(0)],
                     "opening_newtip_before": r["before"][r["columns"].index(1)]})
    fig = {"id": "fig2", "title": "Fig. 2: crack-tip shapes", "panels": panels,
           "caption": ("Opening u(i,m+1) - u(i,m) along the crack layer, in units of eps_c d, "
                       "at the instant the tip bond i_b breaks (solid) and a quarter of the "
                       "break period T later (dashed); the crack first ran "
                       f"{', '.join(str(max(8, int(a * pl.n))) for a in pl.fig2_advance_L)} "
                       f"sites. L = {pl.L:g}. The faces sharpen with speed: the opening stays "
                       "near eps_c d for more sites behind the tip.")}
    return [fig], {"shapes": nums}
