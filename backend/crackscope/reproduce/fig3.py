"""Fig. 3: V against G varying eps_c, E and eta at (d, L) = (1, L); the collapse V/V0 vs G/G0."""

from __future__ import annotations

import math

import numpy as np

from ..static import semi_infinite_tip_strain
from .common import curve_task, fmt_series, ok, physical, rel
from .plan import PAPER, regime_G, strip

LABELS = {"eps_c": "eps_c", "E": "E", "eta": "eta"}


def base_G(pl) -> list[float]:
    n = pl.n
    k1 = n / semi_infinite_tip_strain(n) ** 2
    grid = regime_G(k1, n)
    return sorted(set(grid[pl.base_skip:]) | set(pl.base_extra_G) | set(pl.variant_G))


def series(pl):
    """(label, RunParams base, G list) of every series of the figure."""
    out = [("base", strip(pl.L), base_G(pl))]
    for name, vals in pl.variants.items():
        for v in vals:
            out.append((f"{name}={v:g}", strip(pl.L, **{name: float(v)}), list(pl.variant_G)))
    return out


def _name(label: str) -> str:
    """A series' name in every panel (one legend entry): the base set says its parameters."""
    if label == "base":
        return "base: " + ", ".join(f"{k} = {PAPER[k]:g}" for k in ("eps_c", "E", "eta"))
    return label.replace("=", " = ")


def submit(ctx):
    for label, p, G in series(ctx.plan):
        ctx.submit_vg(f"fig3:{label}", p, G)


def _exact(pl):
    G = sorted({g for _, _, Gs in series(pl) for g in Gs})
    return ("steady_G", {"n": pl.n, "G": G})


def tasks(ctx):
    return [curve_task(ctx.plan.n), _exact(ctx.plan)]


def build(ctx):
    pl = ctx.plan
    curve = ctx.tasks([curve_task(pl.n)])[0]
    cs, Gs = np.array(curve["c"]), np.array(curve["G_over_G0"])
    ex = ctx.tasks([_exact(pl)])[0]
    exact = dict(zip(ex["G_over_G0"], ex["c"]))

    def c_exact_at(g):
        return next(c for x, c in exact.items() if math.isclose(x, g, rel_tol=1e-9))

    all_pts, by_series = [], {}
    for label, p, G in series(pl):
        res = [r for r in ctx.vg(f"fig3:{label}") if ok(r)]
        by_series[label] = (p, res)
        for r in res:
            c_exact = c_exact_at(r["G_over_G0"])
            all_pts.append({"series": label, "G_over_G0": r["G_over_G0"],
                            "V_over_V0": r["V_over_V0"], "V": r["V"], "V_err": r["V_err"],
                            "V_over_V0_steady": c_exact,
                            "rel_diff_vs_steady": rel(r["V_over_V0"], c_exact),
                            "wall_s": r["wall_s"]})
    panels = []
    for name in pl.variants:
        ser = []
        labels = ["base"] + [f"{name}={v:g}" for v in pl.variants[name]]
        for label in labels:
            p, res = by_series[label]
            ser.append(fmt_series(_name(label), [r["G"] for r in res], [r["V"] for r in res]))
        for label in labels:
            p, _ = by_series[label]
            G, V = zip(*(physical(p, c, g) for c, g in zip(cs, Gs)))
            ser.append(fmt_series(f"steady solver, {_name(label)}", G, V, "lines", dash=True,
                                  like=_name(label)))
        fixed = ", ".join(f"{k} = {PAPER[k]:g}" for k in ("E", "eta", "eps_c") if k != name)
        panels.append({"title": f"({'abc'[len(panels)]}) varying {name} ({fixed})",
                       "xlabel": "G", "ylabel": "V", "xlog": True, "ylog": True, "series": ser})
    ser = [fmt_series(_name(label), [r["G_over_G0"] for r in res],
                      [r["V_over_V0"] for r in res]) for label, (p, res) in by_series.items()]
    ser.append(fmt_series(f"steady solver, L/d = {pl.n} (reduced units)", Gs, cs, "lines"))
    ser.append(fmt_series("slope 1", [0.05, 1.0], [0.05, 1.0], "lines", dash=True))
    k1 = pl.n / semi_infinite_tip_strain(pl.n) ** 2
    panels.append({"title": "(d) collapse: V/(d/tau) vs G/G0", "xlabel": "G/G0",
                   "ylabel": "V/V0", "xlog": True, "ylog": True, "series": ser,
                   "vlines": [{"x": 2.4 / pl.n, "name": "paper k1 d/L"},
                              {"x": k1 / pl.n, "name": "exact lower bound"}]})
    # collapse: spread of V/V0 across the series at each shared G/G0
    spread = {}
    for g in pl.variant_G:
        vals = [r["V_over_V0"] for _, (p, res) in by_series.items() for r in res
                if math.isclose(r["G_over_G0"], g, rel_tol=1e-9)]
        if len(vals) > 1:
            spread[f"{g:g}"] = {"n": len(vals), "rel_spread": (max(vals) - min(vals)) / np.mean(vals)}
    diffs = [abs(p["rel_diff_vs_steady"]) for p in all_pts]
    fig = {"id": "fig3", "title": f"Fig. 3: V vs G for eps_c, E, eta (d, L) = (1, {pl.L:g})",
           "panels": panels,
           "caption": ("Markers: time stepping (standard accuracy); dashed lines: the exact "
                       "steady-state solver mapped to each parameter set. (d): every set on "
                       "one curve. Vertical lines: the paper's k1 d/L (k1 = 2.4) and the exact "
                       "V -> 0 limit.")}
    nums = {"points": all_pts, "collapse_spread": spread,
            "max_rel_diff_vs_steady": max(diffs) if diffs else None,
            "median_rel_diff_vs_steady": float(np.median(diffs)) if diffs else None}
    return [fig], nums
