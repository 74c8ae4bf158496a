"""The upper bound: V diverges as G/G0 -> 1.

The exact solver gives 1 - G/G0 = A/c^2 + ... at large c = V/V0 (d = 1), A -> 2:
V/V0 ~ (A/(1 - G/G0))^(1/2), a square-root divergence at G/G0 = 1.  The
time-stepped curve (standard preset: the step follows the crack) is run up to
G/G0 = upper_G's last value and set against the exact solver and the asymptote."""

from __future__ import annotations

import math

from .common import fmt_series
from .plan import eps0_for, strip

C_HIGH = [10.0, 30.0, 100.0]  # beyond ~100, 1 - G/G0 < 1e-5 is below the quadrature's accuracy


def _points(pl):
    return [("point", {"params": strip(pl.L, eps0=eps0_for(g, 0.35)).model_dump(),
                       "accuracy": "standard"}) for g in pl.upper_G]


def _ref(pl):
    return ("steady_G", {"n": pl.n, "G": list(pl.upper_G)})


def tasks(ctx):
    pl = ctx.plan
    return [("steady_curve", {"n": pl.n, "c": C_HIGH}), _ref(pl), *_points(pl)]


def _number(v) -> float:
    return v if isinstance(v, (int, float)) else math.nan


def build(ctx):
    pl = ctx.plan
    r = ctx.tasks([("steady_curve", {"n": pl.n, "c": C_HIGH})])[0]
    A = [c * c * (1 - g) for c, g in zip(r["c"], r["G_over_G0"])]
    ref = ctx.tasks([_ref(pl)])[0]
    runs = ctx.tasks(_points(pl))
    p = strip(pl.L)
    rows = []
    for g, c, run in zip(pl.upper_G, ref["c"], runs):
        V = _number(run["V"]) / p.V0
        exact = c * p.d
        rows.append({"G_over_G0": g, "V_over_V0": V, "V_over_V0_exact": exact,
                     "rel_diff": V / exact - 1.0, "stop_reason": run["stop_reason"],
                     "step_limited": run.get("step_limited"),
                     "sites_per_step": run.get("sites_per_step"),
                     "asymptote": math.sqrt(2.0 / (1.0 - g))})
    x = [1.0 - row["G_over_G0"] for row in rows]
    fig = {"id": "upper", "title": "The upper bound: time stepping against the exact solver",
           "panels": [{"title": f"V/V0 vs 1 - G/G0, L/d = {pl.n}", "xlabel": "1 - G/G0",
                       "ylabel": "V/V0", "xlog": True, "ylog": True, "series": [
                           fmt_series("time stepping (standard)", x,
                                      [row["V_over_V0"] for row in rows]),
                           fmt_series("exact steady solver", x,
                                      [row["V_over_V0_exact"] for row in rows], "lines"),
                           fmt_series("(2/(1 - G/G0))^1/2", x,
                                      [row["asymptote"] for row in rows], "lines",
                                      dash=True)]}],
           "caption": ("The time-stepped V (its step follows the crack) meets the exact "
                       "travelling-wave solver up to the last point and follows the "
                       "divergence V/V0 ~ (2/(1 - G/G0))^1/2.")}
    from ..run import run_point

    inst = run_point(strip(pl.L, eps0=0.35)).stop_reason  # eps0 = eps_c
    worst = max((abs(row["rel_diff"]) for row in rows), default=math.nan)
    return [fig], {"G_over_G0_at_c": dict(zip([f"{c:g}" for c in r["c"]], r["G_over_G0"])),
                   "A_c2_times_1_minus_G": A, "A": A[-1], "eps0_eq_eps_c": inst,
                   "upper_bound_G_over_G0": 1.0, "time_stepped": rows,
                   "time_stepped_max_rel_diff": worst}
