"""Shared pieces of the figure modules."""

from __future__ import annotations

import math

import numpy as np

from ..params import RunParams

#: reduced speeds c = V eta/(k d) of the steady-solver lines
C_GRID = [float(f"{c:.6g}") for c in np.geomspace(1e-2, 30.0, 18)]


def curve_task(n: int) -> tuple[str, dict]:
    return ("steady_curve", {"n": int(n), "c": C_GRID})


def exact_task(n: int) -> tuple[str, dict]:
    return ("exact_static", {"n": int(n)})


def physical(p: RunParams, c: float, G_over_G0: float) -> tuple[float, float]:
    """(G, V) of a reduced point (c, G/G0) for the parameters p."""
    return G_over_G0 * p.G0, c * p.k * p.d / p.eta


def ok(r) -> bool:
    return r is not None and isinstance(r.get("V"), (int, float)) and math.isfinite(r["V"]) \
        and r.get("stop_reason") in ("steady", "completed", "limit")


def rel(a: float, b: float) -> float:
    return a / b - 1.0 if b else math.nan


def loglog_slope(x, y) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def fmt_series(name, x, y, mode="markers", **kw) -> dict:
    return {"name": name, "x": [float(v) for v in x], "y": [float(v) for v in y], "mode": mode,
            **kw}


def interp_loglog(xq: float, x, y) -> float:
    """log-log interpolation of y(x) at xq (x increasing)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    return float(np.exp(np.interp(math.log(xq), np.log(x), np.log(y))))
