"""The files ``crackscope sweep`` writes: sweep.csv, sweep.json and a plotly V–G figure."""

from __future__ import annotations

import math
from pathlib import Path

from .. import jsonsafe
from .toolkit import write_atomic


def write_outputs(view: dict, out: Path) -> list[Path]:
    from ..sweeps.views import results_csv, results_rows

    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "sweep.csv", out / "sweep.json", out / "sweep.html"]
    write_atomic(paths[0], results_csv(view))
    doc = {k: view.get(k) for k in ("id", "name", "status", "spec", "progress", "executor",
                                    "created_at", "finished_at")}
    doc["points"] = results_rows(view)
    write_atomic(paths[1], jsonsafe.dumps(doc, indent=1, default=str))
    write_atomic(paths[2], vg_figure_html(view))
    return paths


def vg_figure_html(view: dict) -> str:
    """A self-contained plotly HTML V–G figure (plotly.js inlined from the installed package)."""
    import plotly.graph_objects as go

    rows = [p for p in view["points"] if p.get("result")]
    spec = view["spec"]

    def num(x):
        return isinstance(x, (int, float)) and math.isfinite(x)

    moving = [p for p in rows if num(p["result"].get("V")) and p["result"]["V"] > 0]
    arrested = [p for p in rows if p["result"].get("stop_reason") == "arrested"]
    fig = go.Figure()
    fig.add_scatter(
        x=[p["result"]["G_over_G0"] for p in moving],
        y=[p["result"]["V_over_V0"] for p in moving], mode="markers+lines", name="V/V0",
        error_y={"type": "data", "visible": True,
                 "array": [(p["result"].get("V_err") or 0) * p["result"]["V_over_V0"]
                           / p["result"]["V"] for p in moving]},
        text=[f"{spec['param']}={p['value']:g}, {p['result']['stop_reason']}" for p in moving])
    if arrested:
        floor = min([p["result"]["V_over_V0"] for p in moving] or [1e-3]) / 3
        fig.add_scatter(x=[p["result"]["G_over_G0"] for p in arrested],
                        y=[floor] * len(arrested), mode="markers", name="arrested (V = 0)",
                        marker={"symbol": "x", "size": 10})
    base = spec.get("base", {})
    fig.update_layout(
        title=f"V–G sweep over {spec['param']} ({spec['accuracy']}): "
              + ", ".join(f"{k}={v:g}" for k, v in base.items() if k != spec["param"]),
        xaxis={"type": "log", "title": "G/G0"}, yaxis={"type": "log", "title": "V/V0"},
        template="plotly_white")
    return fig.to_html(include_plotlyjs=True, full_html=True)
