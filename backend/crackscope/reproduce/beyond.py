"""Beyond the paper: the exponent nu at d/L = 1/100 ... 1/1e8 by the paper's rule and over
all seven points (exact steady solver), time-stepped where affordable, the time-stepped
cross-check at 1/800, the fit of nu - 1 against d/L, and the bounds k1, k2 as d/L -> 0."""

from __future__ import annotations

import math

from ..scaling import fit_nu_minus_1
from ..static import semi_infinite_tip_strain
from ..wiener_hopf import K1_LIMIT, K2_LIMIT
from .common import loglog_slope, ok, rel
from .plan import regime_G, strip

PAPER_NU = {400: 1.13, 200: 1.23, 100: 1.25}
#: (G/G0)/c deep in the linear regime of a wide strip: -> (1 + sqrt 2)/2 as c -> 0
SLOPE = {"n": 10**12, "c": [1e-10, 1e-8, 1e-6, 1e-4, 1e-2]}


def _ts_G(n):
    grid = regime_G(n / semi_infinite_tip_strain(n) ** 2, n)
    return grid[2:5]  # the three central points of the seven


def submit(ctx):
    pl = ctx.plan
    for n in pl.ts_exponent_n:
        ctx.submit_vg(f"nu:{n}", strip(float(n)), _ts_G(n))


def _check(pl, n=None):
    """The time-stepped cross-check at L/d = check_n (moving window 1.5 L behind, 1 L
    ahead, V stable to 1 %, forward Euler at each dt_frac given; two are extrapolated
    to dt -> 0); and the same runs at L/d = 50."""
    out = []
    n = pl.check_n if n is None else n
    for g, dts in pl.check_points:
        for dt in dts:
            p = strip(float(n), eps0=0.35 * g ** 0.5)
            out.append(("point", {"params": p.model_dump(), "accuracy": "standard",
                                  "window": [1.5, 1.0, 0.25], "steady_tol": 0.01,
                                  "dt_frac": dt, "dtype": "float64", "extrapolate": False}))
    return out


def _check_all(pl):
    if not pl.check_n:
        return []
    return _check(pl) + _check(pl, n=50)


def tasks(ctx):
    pl = ctx.plan
    return (_check_all(pl) + [("exponent", {"n": n}) for n in (*pl.beyond_n, *pl.exponent_n)]
            + [("exact_static", {"n": n}) for n in pl.limits_n] + [("slope_at_0", SLOPE)])


def _limits(ctx):
    """k1, k2 against L/d (exact, semi-infinite), their closed-form limits and the
    slope of the infinite lattice's V-G curve at V -> 0."""
    pl = ctx.plan
    rows = ctx.tasks([("exact_static", {"n": n}) for n in pl.limits_n])
    slope = ctx.task("slope_at_0", SLOPE)
    ladder = [{"L_over_d": r["L_over_d"], "k1": r["k1"], "k2": r["k2"],
               "k1_limit_minus_k1_times_L_over_d": (K1_LIMIT - r["k1"]) * r["L_over_d"]}
              for r in rows]
    return {"ladder": ladder, "k1_limit": K1_LIMIT, "k2_limit": K2_LIMIT,
            "k1_approach": "k1 = (1 + sqrt 2) exp(-pi d/(4L)) + O((d/L)^2)",
            "approach_coefficient": math.pi / 4 * K1_LIMIT,
            "slope_at_0": slope, "slope_limit": K1_LIMIT / 2}


def build(ctx):
    pl = ctx.plan
    ex = {r["L_over_d"]: r for r in ctx.tasks([("exponent", {"n": n})
                                                for n in (*pl.exponent_n, *pl.beyond_n)])}
    rows = []
    for n in sorted(ex):
        rows.append({"d_over_L": f"1/{n}", "L_over_d": n, "nu": ex[n]["nu"],
                     "nu_all7": ex[n]["nu_all"], "paper": PAPER_NU.get(n),
                     "diff": ex[n]["nu"] - PAPER_NU[n] if n in PAPER_NU else None,
                     "G_over_G0": ex[n]["G_over_G0"], "V_over_V0": ex[n]["V_over_V0"],
                     "k1_exact": ex[n]["k1"]})
    ts = {}
    for n in pl.ts_exponent_n:
        res = [r for r in ctx.vg(f"nu:{n}") if ok(r)]
        if len(res) == 3:
            nu = loglog_slope([r["G_over_G0"] for r in res], [r["V_over_V0"] for r in res])
            ts[n] = {"nu_time_stepping": nu, "G_over_G0": [r["G_over_G0"] for r in res],
                     "V_over_V0": [r["V_over_V0"] for r in res]}
            if n in ex:
                ts[n]["nu_steady"] = ex[n]["nu"]
            else:  # the steady solver at the same points
                s = ctx.task("steady_G", {"n": n, "G": ts[n]["G_over_G0"]})
                ts[n]["nu_steady"] = loglog_slope(s["G_over_G0"], s["c"])
    check = []
    if pl.check_n:
        big = ctx.tasks(_check(pl))
        small = ctx.tasks(_check(pl, n=50))
        i = 0
        for g, dts in pl.check_points:
            nd = len(dts)
            rs, r50 = big[i:i + nd], small[i:i + nd]
            i += nd
            s = ctx.task("steady_G", {"n": pl.check_n, "G": [rs[0]["G_over_G0"]]})
            v = [r["V_over_V0"] for r in rs]
            # first order in dt: V(0) = (dt1 V2 - dt2 V1)/(dt1 - dt2)
            ext = None
            if nd == 2:
                d1, d2 = dts
                ext = (d1 * v[1] - d2 * v[0]) / (d1 - d2)
            check.append({"L_over_d": pl.check_n, "G_over_G0": rs[0]["G_over_G0"],
                          "dt_frac": list(dts), "V_over_V0_time_stepping": v,
                          "V_over_V0_dt_extrapolated": ext,
                          "V_over_V0_time_stepping_L_over_d_50": [r["V_over_V0"] for r in r50],
                          "V_over_V0_steady": s["c"][0],
                          "rel_diff": rel(v[0], s["c"][0]),
                          "rel_diff_extrapolated": rel(ext, s["c"][0]) if ext else None,
                          "stop_reason": [r["stop_reason"] for r in rs],
                          # a single run's V carries forward Euler's step error
                          "step_bound": [r.get("step_bound") for r in rs],
                          "step_limited": [r.get("step_limited") for r in rs],
                          "wall_s": [r["wall_s"] for r in rs]})
    nus = [(r["L_over_d"], r["nu"]) for r in rows]
    fig = {"id": "nu", "title": "Beyond the paper: the exponent nu and the bounds against d/L",
           "panels": [{"title": "nu: central three points (the paper's rule) and all seven",
                       "xlabel": "d/L", "ylabel": "nu", "xlog": True,
                       "series": [{"name": "exact steady solver", "x": [1 / n for n, _ in nus],
                                   "y": [v for _, v in nus], "mode": "markers"},
                                  {"name": "paper", "x": [1 / n for n in PAPER_NU],
                                   "y": list(PAPER_NU.values()), "mode": "markers"},
                                  {"name": "time stepping",
                                   "x": [1 / n for n in ts], "y":
                                   [v["nu_time_stepping"] for v in ts.values()],
                                   "mode": "markers"}],
                       "hlines": [{"y": 1.0, "name": "nu = 1"}]},
                      {"title": "V/V0 vs G/G0 in the regime (exact)", "xlabel": "G/G0",
                       "ylabel": "V/V0", "xlog": True, "ylog": True,
                       "series": [{"name": f"d/L = 1/{r['L_over_d']}", "x": r["G_over_G0"],
                                   "y": r["V_over_V0"], "mode": "lines"} for r in rows]}],
           "caption": ("Scaling regime 3 G_lb < G/G0 < 0.5 (G_lb the exact V -> 0 limit), "
                       "seven log-spaced G/G0; nu = slope through the central three (and "
                       "through all seven). Right: how k1 and k2 approach "
                       "1 + sqrt 2 and (1 + sqrt 2)^-1/2 as d/L -> 0.")}
    trend = None
    if len(nus) >= 4:
        trend = {"central3": fit_nu_minus_1([r["L_over_d"] for r in rows], [r["nu"] for r in rows]),
                 "all7": fit_nu_minus_1([r["L_over_d"] for r in rows],
                                        [r["nu_all7"] for r in rows])}
    lim = _limits(ctx)
    fig["panels"][0]["series"].insert(1, {"name": "exact, all seven points",
                                          "x": [1 / n for n, _ in nus],
                                          "y": [r["nu_all7"] for r in rows], "mode": "markers"})
    lad = lim["ladder"]
    x = [1 / r["L_over_d"] for r in lad]
    fig["panels"].append({
        "title": "the bounds: distance of k1 and k2 from their limits", "xlabel": "d/L",
        "ylabel": "relative distance", "xlog": True, "ylog": True,
        "series": [{"name": "1 - k1/(1 + sqrt 2) (exact)", "x": x,
                    "y": [1 - r["k1"] / K1_LIMIT for r in lad], "mode": "markers"},
                   {"name": "k2/(1 + sqrt 2)^-1/2 - 1 (exact)", "x": x,
                    "y": [r["k2"] / K2_LIMIT - 1 for r in lad], "mode": "markers"},
                   {"name": "pi d/(4L)", "x": x, "y": [math.pi / 4 * v for v in x],
                    "mode": "lines"}],
        "hlines": [{"y": 1 - 2.4 / K1_LIMIT, "name": "paper k1 = 2.4"},
                   {"y": 1 - 0.64 / K2_LIMIT, "name": "paper k2 = 0.64 (below the limit)"}]})
    return [fig], {"exponents": rows, "time_stepping": {str(k): v for k, v in ts.items()},
                   "check": check, "trend": trend, "limits": lim}
