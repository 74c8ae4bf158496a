"""Tip history and the steady crack speed fitted after the transient."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..kernels import EV_COL, EV_KIND, EV_ROW, EV_T, EV_TIP

#: Blocks of the tip path used to fit V, in units of L (at least 4 sites).
BLOCK_L = 0.125


def fit_block(p, block_L: float | None = None) -> float:
    """Length of the blocks of tip path the speed fit averages over (``block_L`` in L,
    BLOCK_L by default; at least 4 sites)."""
    return max(4.0 * p.d, (BLOCK_L if block_L is None else block_L) * p.L)


def tip_moves(events: np.ndarray, tip0: int) -> tuple[np.ndarray, np.ndarray]:
    """(t, tip count) of the events that moved the tip past ``tip0`` and each other."""
    tips = events[:, EV_TIP]
    prev = np.concatenate(([tip0], tips[:-1]))
    moved = tips != prev
    return events[moved, EV_T], tips[moved]


def ligament_jumps(events: np.ndarray, tip0: int, row: int) -> tuple[np.ndarray, ...]:
    """The crack-layer breaks that took the tip past intact bonds, a ligament left
    behind (kernels.LIGAMENT_MAX): their times, the first intact column passed and
    the column that broke."""
    tips = events[:, EV_TIP]
    prev = np.concatenate(([tip0], tips[:-1]))
    jump = ((events[:, EV_KIND] == 0) & (events[:, EV_ROW] == row) & (events[:, EV_COL] > prev)
            & (tips > prev))
    return events[jump, EV_T], prev[jump], events[jump, EV_COL]


def tip_history(events: np.ndarray, tip0: int, d: float) -> tuple[np.ndarray, np.ndarray]:
    """(t, x_tip) at t = 0 and at every event that moved the tip."""
    t, tips = tip_moves(events, tip0)
    return np.concatenate(([0.0], t)), np.concatenate(([tip0], tips)) * d


@dataclass(frozen=True)
class SpeedFit:
    V: float            # steady speed (slope of x_tip(t) after the transient)
    V_err: float        # standard error from the scatter of block speeds
    t_steady: float     # when the transient ended
    x_steady: float     # tip position at that instant
    blocks: int         # number of steady blocks used
    drift: float        # (late - early) steady block speed, relative to V
    block_speeds: tuple[float, ...] = ()

    @property
    def rel_err(self) -> float:
        return self.V_err / self.V if self.V > 0 else math.inf


NO_FIT = SpeedFit(math.nan, math.inf, math.nan, math.nan, 0, math.nan)


def is_steady(fit: SpeedFit, tol: float) -> bool:
    """Enough steady blocks, V known to ``tol`` and no drift beyond it."""
    return (fit.blocks >= 8 and fit.rel_err < tol
            and abs(fit.drift) < 2.0 * tol + 4.0 * fit.rel_err)


def block_speeds(t: np.ndarray, x: np.ndarray, block: float):
    """Mean speed over consecutive stretches of the tip path, each ``block`` long."""
    if len(x) < 2:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    edges = np.arange(x[0], x[-1] + 1e-9, block)
    idx = np.searchsorted(x, edges, side="left")
    idx = np.unique(idx[idx < len(x)])
    if len(idx) < 2:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    dx, dt = np.diff(x[idx]), np.diff(t[idx])
    ok = dt > 0
    return dx[ok] / dt[ok], t[idx[:-1]][ok], idx[:-1][ok]


def fit_speed(t: np.ndarray, x: np.ndarray, *, block: float, x_max: float = math.inf,
              tol: float = 0.01, min_blocks: int = 4) -> SpeedFit:
    """Fit V once the transient is over.

    The path is cut into blocks of length ``block``; the steady speed is the
    median of the last third of the block speeds, and the transient ends at the
    first block from which every later block lies within ``tol`` (or three
    times the late scatter, whichever is larger) of it.  V is the least-squares
    slope of x(t) from there on; V_err the standard error of the steady block
    speeds.  Points beyond ``x_max`` (the far-edge zone) are left out.
    """
    keep = x <= x_max
    t, x = t[keep], x[keep]
    v, tb, ib = block_speeds(t, x, block)
    if len(v) < min_blocks:
        return NO_FIT
    late = v[-max(2, len(v) // 3):]
    ref = float(np.median(late))
    if not ref > 0:
        return NO_FIT
    spread = float(np.median(np.abs(late - ref)))
    band = max(tol * ref, 3.0 * 1.4826 * spread)
    outside = np.nonzero(np.abs(v - ref) > band)[0]
    b0 = int(outside[-1]) + 1 if len(outside) else 0
    steady = v[b0:]
    if len(steady) < min_blocks:
        return NO_FIT
    i0 = int(ib[b0])
    ts, xs = t[i0:], x[i0:]
    tc = ts - ts.mean()  # the slope by its normal equation: free of the time unit's scale
    V = float(np.dot(tc, xs - xs.mean()) / np.dot(tc, tc))
    err = float(np.std(steady, ddof=1) / math.sqrt(len(steady)))
    half = len(steady) // 2
    drift = float((np.mean(steady[half:]) - np.mean(steady[:half])) / V) if V > 0 else math.nan
    return SpeedFit(V, err, float(tb[b0]), float(x[i0]), len(steady), drift,
                    tuple(float(s) for s in steady))


def fallback_speed(t: np.ndarray, x: np.ndarray) -> SpeedFit:
    """V from the second half of the path when no steady state was detected.

    V_err is half the difference of the speeds over the two quarters: an honest
    size for what the missing steady state leaves open.
    """
    if len(x) < 5 or x[-1] <= x[0]:
        return NO_FIT
    h, q = len(x) // 2, (3 * len(x)) // 4
    speed = lambda a, b: (x[b] - x[a]) / (t[b] - t[a]) if t[b] > t[a] else math.nan  # noqa: E731
    V = speed(h, len(x) - 1)
    err = 0.5 * abs(speed(q, len(x) - 1) - speed(h, q))
    return SpeedFit(float(V), float(err), float(t[h]), float(x[h]), 0, math.nan)
