"""One figure description, two renderings: plotly (the HTML report) and matplotlib (PNG).

A figure is a dict::

    {"id": "fig3", "title": ..., "caption": ...,
     "panels": [{"title", "xlabel", "ylabel", "xlog", "ylog",
                 "series": [{"name", "x", "y", "mode": "markers"|"lines", "dash"}],
                 "vlines": [{"x", "name"}], "hlines": [{"y", "name"}]}]}
"""

from __future__ import annotations

import math

COLORS = ["#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
          "#7f7f7f", "#17becf", "#bcbd22"]
SYMBOLS = ["circle", "square", "diamond", "triangle-up", "triangle-down", "cross", "x",
           "star", "pentagon", "hexagon"]
MPL_MARKERS = ["o", "s", "D", "^", "v", "P", "X", "*", "p", "h"]


def _clean(v):
    return [None if (x is None or (isinstance(x, float) and not math.isfinite(x))) else x
            for x in v]


def to_plotly(fig: dict):
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    panels = fig["panels"]
    cols = min(len(panels), 3)
    rows = (len(panels) + cols - 1) // cols
    f = make_subplots(rows=rows, cols=cols, subplot_titles=[p.get("title", "") for p in panels],
                      horizontal_spacing=0.08, vertical_spacing=0.14)
    for k, p in enumerate(panels):
        r, c = k // cols + 1, k % cols + 1
        for j, s in enumerate(p["series"]):
            color = s.get("color", COLORS[j % len(COLORS)])
            lines = s.get("mode", "markers") == "lines"
            f.add_trace(go.Scatter(
                x=_clean(s["x"]), y=_clean(s["y"]), name=s["name"],
                legendgroup=f"p{k}", showlegend=True,
                mode="lines" if lines else "markers",
                line=dict(color=color, dash="dash" if s.get("dash") else "solid"),
                marker=dict(color=color, symbol=SYMBOLS[j % len(SYMBOLS)], size=7)),
                row=r, col=c)
        for v in p.get("vlines", []):
            f.add_vline(x=math.log10(v["x"]) if p.get("xlog") else v["x"], row=r, col=c,
                        line=dict(dash="dot", color="gray"))
        for h in p.get("hlines", []):
            f.add_hline(y=math.log10(h["y"]) if p.get("ylog") else h["y"], row=r, col=c,
                        line=dict(dash="dot", color="black"))
        f.update_xaxes(title_text=p.get("xlabel", ""), type="log" if p.get("xlog") else "linear",
                       row=r, col=c)
        f.update_yaxes(title_text=p.get("ylabel", ""), type="log" if p.get("ylog") else "linear",
                       row=r, col=c)
    f.update_layout(title=fig.get("title", ""), height=420 * rows, width=1200,
                    legend=dict(font=dict(size=10)), template="plotly_white")
    return f


def to_png(fig: dict, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = fig["panels"]
    cols = min(len(panels), 3)
    rows = (len(panels) + cols - 1) // cols
    mf, axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.2 * rows), squeeze=False)
    for k, p in enumerate(panels):
        ax = axes[k // cols][k % cols]
        for j, s in enumerate(p["series"]):
            color = s.get("color", COLORS[j % len(COLORS)])
            x = [float("nan") if v is None else v for v in s["x"]]
            y = [float("nan") if v is None else v for v in s["y"]]
            if s.get("mode", "markers") == "lines":
                ax.plot(x, y, "--" if s.get("dash") else "-", color=color, label=s["name"], lw=1.3)
            else:
                ax.plot(x, y, MPL_MARKERS[j % len(MPL_MARKERS)], color=color, label=s["name"],
                        ms=5, mfc="none" if j else color)
        for v in p.get("vlines", []):
            ax.axvline(v["x"], ls=":", color="gray")
        for h in p.get("hlines", []):
            ax.axhline(h["y"], ls=":", color="black")
        if p.get("xlog"):
            ax.set_xscale("log")
        if p.get("ylog"):
            ax.set_yscale("log")
        ax.set_xlabel(p.get("xlabel", ""))
        ax.set_ylabel(p.get("ylabel", ""))
        ax.set_title(p.get("title", ""), fontsize=10)
        ax.legend(fontsize=7)
    for k in range(len(panels), rows * cols):
        axes[k // cols][k % cols].axis("off")
    mf.suptitle(fig.get("title", ""), fontsize=11)
    mf.tight_layout()
    mf.savefig(path, dpi=110)
    plt.close(mf)
