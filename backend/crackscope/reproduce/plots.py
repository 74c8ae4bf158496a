"""One figure description, two renderings: plotly (the HTML report) and matplotlib (PNG).

A figure is a dict::

    {"id": "fig3", "title": ..., "caption": ...,
     "panels": [{"title", "xlabel", "ylabel", "xlog", "ylog",
                 "series": [{"name", "x", "y", "mode": "markers"|"lines", "dash",
                             "like": name of the series whose colour it takes}],
                 "vlines": [{"x", "name"}], "hlines": [{"y", "name"}]}]}

Both renderers draw each panel on the axes of :func:`.axes.panel_axes` (ranges and log
ticks from the data), give a series one colour, marker and legend entry across the
figure (:func:`.axes.styles`), and draw reference lines at their data values.  The PNG's
axes, read back from matplotlib once it is drawn, go beside it in ``<id>.axes.json``.
"""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

from .axes import grid, panel_axes, styles, tick_label

#: ten familiar colours, then ten darker ones: a figure's series (up to 20) all differ
COLORS = ["#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
          "#7f7f7f", "#17becf", "#bcbd22", "#222a2a", "#b68100", "#750d86", "#00a08b",
          "#fb00d1", "#6c7c32", "#862a16", "#1616a7", "#a777f1", "#620042"]
SYMBOLS = ["circle", "square", "diamond", "triangle-up", "triangle-down", "cross", "x",
           "star", "pentagon", "hexagon"]
MPL_MARKERS = ["o", "s", "D", "^", "v", "P", "X", "*", "p", "h"]
#: characters of a panel title's line on the page, by the number of columns
TITLE_CHARS = {1: 120, 2: 60, 3: 38}


def figure_axes(fig: dict) -> list[dict]:
    """Every panel's axes: the one computation both renderers draw with."""
    return [panel_axes(p) for p in fig["panels"]]


def _clean(v):
    return [None if (x is None or (isinstance(x, float) and not math.isfinite(x))) else x
            for x in v]


def _color(style: dict, name: str) -> str:
    return COLORS[style[name] % len(COLORS)]


def _legend(name: str, shown: set) -> dict:
    first = name not in shown
    shown.add(name)
    return {"name": name, "legendgroup": name, "showlegend": first}


def _plotly_axis(axis: dict, title: str) -> dict:
    lo, hi = axis["range"]
    out = {"title_text": title, "type": "log" if axis["log"] else "linear",
           "autorange": False, "range": [math.log10(lo), math.log10(hi)] if axis["log"]
           else [lo, hi]}
    if axis["ticks"]:
        out.update(tickmode="array", tickvals=axis["ticks"],
                   ticktext=[tick_label(t, "html") for t in axis["ticks"]])
    return out


def _plotly_panel(f, p: dict, ax: dict, r: int, c: int, style: dict, shown: set) -> None:
    import plotly.graph_objects as go

    for s in p["series"]:
        color, lines = _color(style, s["name"]), s.get("mode", "markers") == "lines"
        f.add_trace(go.Scatter(
            x=_clean(s["x"]), y=_clean(s["y"]), mode="lines" if lines else "markers",
            line=dict(color=color, dash="dash" if s.get("dash") else "solid"),
            marker=dict(color=color, symbol=SYMBOLS[style[s["name"]] % len(SYMBOLS)], size=7),
            **_legend(s["name"], shown)), row=r, col=c)
    for v in p.get("vlines", []):
        f.add_vline(x=v["x"], row=r, col=c, line=dict(dash="dot", color=_color(style, v["name"])),
                    **_legend(v["name"], shown))
    for h in p.get("hlines", []):
        f.add_hline(y=h["y"], row=r, col=c, line=dict(dash="dot", color=_color(style, h["name"])),
                    **_legend(h["name"], shown))
    f.update_xaxes(**_plotly_axis(ax["x"], p.get("xlabel", "")), row=r, col=c)
    f.update_yaxes(**_plotly_axis(ax["y"], p.get("ylabel", "")), row=r, col=c)


def to_plotly(fig: dict, axes: list[dict] | None = None):
    from plotly.subplots import make_subplots

    panels = fig["panels"]
    axes = axes or figure_axes(fig)
    rows, cols = grid(len(panels))
    titles = ["<br>".join(textwrap.wrap(p.get("title", ""), TITLE_CHARS[cols])) for p in panels]
    f = make_subplots(rows=rows, cols=cols, subplot_titles=titles,
                      horizontal_spacing=0.1 if cols == 2 else 0.08, vertical_spacing=0.14)
    style, shown = styles(fig), set()
    for k, (p, ax) in enumerate(zip(panels, axes)):
        _plotly_panel(f, p, ax, k // cols + 1, k % cols + 1, style, shown)
    f.update_annotations(yshift=10, font_size=14)  # the panel titles clear a top tick label
    # tall enough for the legend to show every entry without scrolling
    height = max(420 * rows, 220 + 20 * len(style))
    wrapped = any("<br>" in t for t in titles)  # two-line panel titles: room above them
    f.update_layout(title=fig.get("title", ""), height=height + 20 * wrapped, width=1200,
                    margin=dict(t=120 if wrapped else 100),
                    legend=dict(font=dict(size=10), tracegroupgap=0), template="plotly_white")
    return f


def _mpl_axis(ax, which: str, axis: dict) -> None:
    from matplotlib.ticker import NullFormatter

    if axis["log"]:
        getattr(ax, f"set_{which}scale")("log")
    getattr(ax, f"set_{which}lim")(*axis["range"])
    if axis["ticks"]:
        getattr(ax, f"set_{which}ticks")(axis["ticks"],
                                         labels=[tick_label(t, "tex") for t in axis["ticks"]])
        getattr(ax, f"{which}axis").set_minor_formatter(NullFormatter())


def _mpl_panel(ax, p: dict, axes: dict, style: dict) -> None:
    for s in p["series"]:
        i, color = style[s["name"]], _color(style, s["name"])
        x = [float("nan") if v is None else v for v in s["x"]]
        y = [float("nan") if v is None else v for v in s["y"]]
        if s.get("mode", "markers") == "lines":
            ax.plot(x, y, "--" if s.get("dash") else "-", color=color, label=s["name"], lw=1.3)
        else:
            ax.plot(x, y, MPL_MARKERS[i % len(MPL_MARKERS)], color=color, label=s["name"],
                    ms=5, mfc="none" if i else color)
    for v in p.get("vlines", []):
        ax.axvline(v["x"], ls=":", color=_color(style, v["name"]), label=v["name"])
    for h in p.get("hlines", []):
        ax.axhline(h["y"], ls=":", color=_color(style, h["name"]), label=h["name"])
    _mpl_axis(ax, "x", axes["x"])
    _mpl_axis(ax, "y", axes["y"])
    ax.set_xlabel(p.get("xlabel", ""))
    ax.set_ylabel(p.get("ylabel", ""))
    ax.set_title(p.get("title", ""), fontsize=10)
    ax.legend(fontsize=7)


def drawn_axes(ax) -> dict:
    """What a drawn matplotlib panel shows: scale and limits of both axes."""
    return {w: {"scale": getattr(ax, f"get_{w}scale")(), "lim": list(getattr(ax, f"get_{w}lim")())}
            for w in "xy"}


def to_png(fig: dict, path, axes: list[dict] | None = None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = fig["panels"]
    axes = axes or figure_axes(fig)
    rows, cols = grid(len(panels))
    mf, grid_axes = plt.subplots(rows, cols, figsize=(5.2 * cols, 4.2 * rows), squeeze=False)
    style = styles(fig)
    for k, (p, ax) in enumerate(zip(panels, axes)):
        _mpl_panel(grid_axes[k // cols][k % cols], p, ax, style)
    for k in range(len(panels), rows * cols):
        grid_axes[k // cols][k % cols].axis("off")
    mf.suptitle(fig.get("title", ""), fontsize=11)
    mf.tight_layout()
    mf.savefig(path, dpi=110)
    drawn = [{"title": p.get("title", ""), **drawn_axes(grid_axes[k // cols][k % cols])}
             for k, p in enumerate(panels)]
    plt.close(mf)
    Path(path).with_suffix(".axes.json").write_text(json.dumps(drawn, indent=1))
