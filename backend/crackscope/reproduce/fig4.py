"""Fig. 4: V against G varying d at L = L_base and L at d = 1; the collapse; the unit question.

docs/physics.md: the paper's V0 = d/tau = E d/eta, the lattice's own speed unit d k/eta = E d^2/eta.
"""

from __future__ import annotations

import math


from ..static import semi_infinite_tip_strain
from .common import curve_task, fmt_series, ok
from .fig3 import base_G
from .plan import strip


def series(pl):
    """(label, RunParams, G list, group) for every (d, L) set but the base."""
    out = []
    for L in pl.fig4_L:
        p = strip(L)
        out.append((f"d=1,L={L:g}", p, _G(pl, p), "L"))
    for d in pl.fig4_d:
        p = strip(pl.L, d=d)
        out.append((f"d={d:g},L={pl.L:g}", p, _G(pl, p), "d"))
    return out


def _G(pl, p):
    return list(pl.fig4_G_big if p.n >= pl.fig4_big_n else pl.fig4_G)


def _ns(pl):
    return sorted({strip(pl.L).n} | {p.n for _, p, _, _ in series(pl)})


def submit(ctx):
    ctx.submit_vg("fig3:base", strip(ctx.plan.L), base_G(ctx.plan))  # the same job as Fig. 3's
    for label, p, G, _ in series(ctx.plan):
        ctx.submit_vg(f"fig4:{label}", p, G)


def tasks(ctx):
    return [curve_task(n) for n in _ns(ctx.plan)]


def build(ctx):
    pl = ctx.plan
    curves = {c["L_over_d"]: c for c in ctx.tasks(tasks(ctx))}
    base = strip(pl.L)
    sets = [(f"d=1,L={pl.L:g}", base, "both", [r for r in ctx.vg("fig3:base") if ok(r)])]
    for label, p, G, group in series(pl):
        sets.append((label, p, group, [r for r in ctx.vg(f"fig4:{label}") if ok(r)]))
    pa, pb, pc, pd = [], [], [], []
    for label, p, group, res in sets:
        G = [r["G"] for r in res]
        V = [r["V"] for r in res]
        if group in ("d", "both"):
            pa.append(fmt_series(label, G, V))
        if group in ("L", "both"):
            pb.append(fmt_series(label, G, V))
        gg = [r["G_over_G0"] for r in res]
        pc.append(fmt_series(label, gg, [r["V_over_V0"] for r in res]))
        pd.append(fmt_series(label, gg, [r["V"] * p.eta / (p.k * p.d) for r in res]))
    for n in _ns(pl):
        c = curves[n]
        pd.append(fmt_series(f"steady L/d={n}", c["G_over_G0"], c["c"], "lines", dash=True))
    for label, p, group, _ in sets:
        c = curves[p.n]
        pc.append(fmt_series(f"steady {label}", c["G_over_G0"], [x * p.d for x in c["c"]],
                             "lines", dash=True, like=label))
    vl = [{"x": 2.4 / n, "name": f"k1 d/L, L/d={n}"} for n in _ns(pl)]
    panels = [
        {"title": f"(a) varying d, L = {pl.L:g}", "xlabel": "G", "ylabel": "V", "xlog": True,
         "ylog": True, "series": pa},
        {"title": "(b) varying L, d = 1", "xlabel": "G", "ylabel": "V", "xlog": True,
         "ylog": True, "series": pb},
        {"title": "(c) V/(d/tau) vs G/G0 (the paper's unit)", "xlabel": "G/G0",
         "ylabel": "V/(d/tau)", "xlog": True, "ylog": True, "series": pc, "vlines": vl},
        {"title": "(c') V/(d k/eta) vs G/G0 (the lattice's unit)", "xlabel": "G/G0",
         "ylabel": "V eta/(k d)", "xlog": True, "ylog": True, "series": pd, "vlines": vl},
    ]
    # the unit question, at the G/G0 that every set shares
    shared = pl.fig4_G_big[-1]
    unit = []
    for label, p, group, res in sets:
        for r in res:
            if math.isclose(r["G_over_G0"], shared, rel_tol=1e-9):
                unit.append({"set": label, "d": p.d, "L": p.L, "L_over_d": p.n,
                             "V": r["V"], "V_over_d_over_tau": r["V_over_V0"],
                             "V_over_dk_over_eta": r["V"] * p.eta / (p.k * p.d)})

    def spread(key, group):
        v = [u[key] for u in unit if group is None or u["set"] in group]
        return max(v) / min(v) if len(v) > 1 else None

    d_sets = [lab for lab, _, g, _ in sets if g in ("d", "both")]
    k1 = {n: n / semi_infinite_tip_strain(n) ** 2 for n in _ns(pl)}
    nums = {"unit_check_G_over_G0": shared, "unit_check": unit,
            "fig4a_ratio_max_min_paper_unit": spread("V_over_d_over_tau", d_sets),
            "fig4a_ratio_max_min_lattice_unit": spread("V_over_dk_over_eta", d_sets),
            "exact_lower_bound_k1": k1}
    fig = {"id": "fig4", "title": "Fig. 4: V vs G for d and L", "panels": panels,
           "caption": ("Markers: time stepping; dashed: the exact steady solver. (c) uses the "
                       "paper's V0 = d/tau = E d/eta, (c') the lattice's own unit d k/eta = "
                       "E d^2/eta. Vertical lines: G/G0 = 2.4 d/L.")}
    return [fig], nums
