"""Each panel's axes, computed once from its data and given to both renderers.

plotly's autorange cannot be trusted on a log axis: a shape or a value <= 0 there is
clipped far below the data (ten spans down), which dragged the report's collapse
panels to 1e-68.  So every panel gets its ranges (and, on log axes, its ticks) from
its own series and reference lines here, and plotly and matplotlib draw the same.
"""

from __future__ import annotations

import math

#: margin on each side, as a fraction of the span (of log10 on log axes)
PAD = 0.05
#: at most this many labelled ticks on a log axis
MOST_TICKS = 7


def panel_axes(panel: dict) -> dict:
    """{"x": axis, "y": axis}, each {"log", "range" (data units), "ticks" (log axes)}."""
    lines = {"x": [v["x"] for v in panel.get("vlines", [])],
             "y": [h["y"] for h in panel.get("hlines", [])]}
    out = {}
    for name in "xy":
        log = bool(panel.get(f"{name}log"))
        values = [v for s in panel["series"] for v in s[name]] + lines[name]
        lo, hi = extent(values, log)
        out[name] = {"log": log, "range": [lo, hi], "ticks": log_ticks(lo, hi) if log else None}
    return out


def usable(values, log: bool) -> list[float]:
    """The values an axis can show: finite, and positive on a log axis."""
    return [float(v) for v in values
            if v is not None and math.isfinite(v) and (v > 0 or not log)]


def extent(values, log: bool) -> tuple[float, float]:
    """The data's extent with a margin of PAD (a lone value gets a range of its own)."""
    vals = usable(values, log)
    if not vals:
        return (1.0, 10.0) if log else (0.0, 1.0)
    if log:
        a, b = math.log10(min(vals)), math.log10(max(vals))
        pad = PAD * (b - a) if b - a > 0.2 else 0.1
        return 10 ** (a - pad), 10 ** (b + pad)
    a, b = min(vals), max(vals)
    pad = PAD * (b - a) if b > a else (0.1 * abs(a) or 0.5)
    return a - pad, b + pad


def _decimal(mantissa: int, exponent: int) -> float:
    return float(f"{mantissa}e{exponent}")


def log_ticks(lo: float, hi: float) -> list[float]:
    """1-2-5 ticks inside [lo, hi]; decades only (every k-th) when that is too many;
    1 … 9 when the range holds fewer than two."""
    first, last = math.floor(math.log10(lo)), math.ceil(math.log10(hi))

    def inside(mantissas):
        return [t for e in range(first, last + 1) for m in mantissas
                if lo <= (t := _decimal(m, e)) <= hi]

    ticks = inside((1, 2, 5))
    if len(ticks) > MOST_TICKS:
        ticks = inside((1,))
        ticks = ticks[::math.ceil(len(ticks) / MOST_TICKS)]
    if len(ticks) < 2:
        ticks = inside(range(1, 10))
        ticks = ticks[::math.ceil(len(ticks) / MOST_TICKS)]
    return ticks


def tick_label(value: float, style: str) -> str:
    """A log tick's label: plain from 0.001 to 10^4, else m·10^e ("html" or "tex")."""
    exponent = math.floor(math.log10(value) + 1e-9)
    if -3 <= exponent <= 4:
        return f"{value:g}"
    mantissa = round(value / 10 ** exponent)
    if style == "tex":
        head = "" if mantissa == 1 else rf"{mantissa}\times"
        return rf"${head}10^{{{exponent}}}$"
    head = "" if mantissa == 1 else f"{mantissa}×"
    return f"{head}10<sup>{exponent}</sup>"


def styles(fig: dict) -> dict[str, int]:
    """One style index per series name across the figure's panels (first seen, first):
    the same series has one colour and marker in every panel and one legend entry.  A
    series with ``"like": name`` (a model line beside its data) takes that name's index."""
    names: dict[str, int] = {}
    likes: dict[str, str] = {}
    for p in fig["panels"]:
        for s in p["series"]:
            if s.get("like"):
                likes[s["name"]] = s["like"]
            else:
                names.setdefault(s["name"], len(names))
        for line in (*p.get("vlines", []), *p.get("hlines", [])):
            names.setdefault(line["name"], len(names))
    for name, like in likes.items():
        names[name] = names[like] if like in names else names.setdefault(name, len(names))
    return names


def grid(n_panels: int) -> tuple[int, int]:
    """(rows, cols) of a figure: two columns for four panels, else up to three."""
    cols = 2 if n_panels == 4 else min(n_panels, 3)
    return (n_panels + cols - 1) // cols, cols
