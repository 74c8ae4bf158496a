"""Fig. 1b: x_tip(t) for three eps0, and the inset V(t)."""

from __future__ import annotations

from .common import fmt_series
from .plan import strip


def _payloads(pl):
    return [("trace", {"params": strip(pl.L, eps0=e).model_dump(), "accuracy": "standard"})
            for e in pl.fig1_eps0]


def tasks(ctx):
    return _payloads(ctx.plan)


def build(ctx):
    pl = ctx.plan
    res = ctx.tasks(_payloads(pl))
    series, nums = [], []
    inset = None
    for e, r in zip(pl.fig1_eps0, res):
        series.append(fmt_series(f"eps0 = {e:g}", r["t"], r["x"], "lines"))
        nums.append({"eps0": e, "V": r["V"], "V_err": r["V_err"], "V_over_V0": r["V_over_V0"],
                     "t_steady": r["t_steady"], "stop_reason": r["stop_reason"],
                     "wall_s": r["wall_s"]})
        if abs(e - pl.fig1_inset) < 1e-12:
            inset = r
    panels = [{"title": f"x_tip(t), (E, eta, eps_c, d, L) = (100, 80, 0.35, 1, {pl.L:g})",
               "xlabel": "t", "ylabel": "x_tip", "series": series}]
    if inset is not None:
        panels.append({"title": f"inset: V(t) at eps0 = {pl.fig1_inset:g}", "xlabel": "t",
                       "ylabel": "V (block speed)",
                       "series": [fmt_series("V over blocks of L/8", inset["block_t"],
                                             inset["block_V"]),
                                  fmt_series("steady V (fit)",
                                             [inset["block_t"][0], inset["block_t"][-1]],
                                             [inset["V"], inset["V"]], "lines", dash=True)]})
    fig = {"id": "fig1", "title": "Fig. 1b: crack-tip position and speed", "panels": panels,
           "caption": ("Time stepping (standard accuracy, moving window), W = 8L, a0 = 2L; "
                       "each run stops once V is stable to 0.3 %. The inset shows the speed "
                       "over successive blocks of L/8 of the tip path: a short transient, then "
                       "a constant V.")}
    return [fig], {"runs": nums}
