"""``crackscope accuracy``: what each bit of accuracy costs in wall time.

For a slow, a middle and a fast crack, run a ladder of settings and compare
each V with a dt -> 0 Richardson extrapolation (forward Euler is first order,
so V* = 2 V(dt/2) - V(dt) from the two finest float64 runs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .accuracy import PRESETS, Accuracy
from .params import RunParams
from .run import run_point

EPS0 = (0.07, 0.2, 0.3)
#: Every rung of the ladder runs the same tip path (this many L past a0), so the
#: rungs differ only by their settings; V is fitted after the detected transient.
LADDER_PATH_L = 3.0


@dataclass
class Row:
    eps0: float
    setting: str
    V: float
    V_err: float
    wall_s: float
    rel_error: float = math.nan


def ladder() -> list[Accuracy]:
    base = PRESETS["standard"].with_(steady_tol=None, extrapolate=False)
    rungs = [base.with_(name=f"dt={f:g} f64", dt_frac=f) for f in (1.0, 0.5, 0.25, 0.125)]
    rungs += [base.with_(name=f"dt={f:g} f32", dt_frac=f, dtype="float32") for f in (1.0, 0.5)]
    return rungs


def measure(p: RunParams, progress=print, on_row=None) -> tuple[list[Row], float, float]:
    """Rows for one crack, the extrapolated V* and the observed order in dt.

    ``on_row(row)`` is called as each run finishes (its rel_error still NaN)."""
    on_row = on_row or (lambda row: None)
    runs = {}
    end = p.crack_cols + int(LADDER_PATH_L * p.n)
    for acc in ladder():
        r = run_point(p, acc, max_tip=end)
        runs[acc.name] = Row(p.eps0, acc.name, r.V, r.V_err, r.wall_s)
        on_row(runs[acc.name])
        progress(f"  eps0={p.eps0:g} {acc.name:<12} V={r.V:.6g} ({r.wall_s:.1f} s, {r.stop_reason})")
    v1, v2, v3 = (runs[f"dt={f:g} f64"].V for f in (0.5, 0.25, 0.125))
    v_star = 2.0 * v3 - v2
    order = math.log2(abs(v1 - v2) / abs(v2 - v3)) if v2 != v3 else math.nan
    rows = list(runs.values())
    for preset in PRESETS.values():
        r = run_point(p, preset)
        rows.append(Row(p.eps0, f"preset {preset.name}", r.V, r.V_err, r.wall_s))
        on_row(rows[-1])
        progress(f"  eps0={p.eps0:g} preset {preset.name:<9} V={r.V:.6g} ({r.wall_s:.1f} s)")
    rows.append(Row(p.eps0, "Richardson 0.5/0.25", 2 * runs["dt=0.25 f64"].V - runs["dt=0.5 f64"].V,
                    math.nan, runs["dt=0.25 f64"].wall_s + runs["dt=0.5 f64"].wall_s))
    for row in rows:
        row.rel_error = abs(row.V / v_star - 1.0)
    return rows, v_star, order


def table_markdown(rows: list[Row], extrap: dict) -> str:
    out = ["| ε0 | setting | V | error vs dt→0 | wall s |", "|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r.eps0:g} | {r.setting} | {r.V:.6g} | {100 * r.rel_error:.3f} % | {r.wall_s:.2f} |")
    out.append("")
    for eps0, (v, order) in extrap.items():
        out.append(f"- ε0 = {eps0:g}: extrapolated V* = {v:.6g}, observed order in dt {order:.2f}")
    return "\n".join(out)


def write_figure(rows: list[Row], path: str) -> None:
    import plotly.graph_objects as go

    fig = go.Figure()
    for eps0 in sorted({r.eps0 for r in rows}):
        sel = [r for r in rows if r.eps0 == eps0 and r.rel_error > 0]
        fig.add_trace(go.Scatter(x=[r.wall_s for r in sel], y=[r.rel_error for r in sel],
                                 mode="markers+text", text=[r.setting for r in sel],
                                 textposition="top center", name=f"ε0 = {eps0:g}"))
    fig.update_layout(title="Error in V against wall time", xaxis_title="wall time (s)",
                      yaxis_title="|V/V* − 1|", xaxis_type="log", yaxis_type="log")
    fig.write_html(path, include_plotlyjs=True)
