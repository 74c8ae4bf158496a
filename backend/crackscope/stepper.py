"""Simulation: owns a LatticeState and advances it with the compiled loop.

Python runs only between calls of the compiled loop: to drain break events,
to shift the moving window, and to hand control back to observers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import kernels as K
from .lattice import initial_state, set_grip_strain, shift_window
from .params import RunParams


@dataclass(frozen=True)
class Window:
    """Moving window: columns kept behind and ahead of the tip, in units of L."""

    behind: float = 3.0
    ahead: float = 1.5
    chunk: float = 0.25  # how far the tip moves before the window shifts

    def columns(self, p: RunParams) -> tuple[int, int, int]:
        c = lambda x: max(4, int(math.ceil(x * p.n)))  # noqa: E731
        return c(self.behind), c(self.ahead), c(self.chunk)


@dataclass(frozen=True)
class Effects:
    """Which physics the compiled loop runs."""

    all_bonds: bool = True        # every bond may break (else only the crack layer)
    shear_breaks: bool = True     # shear bonds may break (with all_bonds)
    mass: float = 0.0             # bead mass m (inertia when > 0)
    disorder_width: float = 0.0   # relative width of the threshold distribution
    disorder_seed: int = 0


class Simulation:
    """One running lattice.  ``advance`` returns a kernel stop code."""

    def __init__(self, p: RunParams, *, dt_frac: float = 0.5, dtype=np.float64,
                 effects: Effects = Effects(), window: Window | None = None,
                 event_capacity: int = 4096, flaw=None):
        if not 0 < dt_frac <= 1:
            raise ValueError(f"dt_frac must be in (0, 1], got {dt_frac}")
        self.p = p
        self.effects = effects
        self.window = window
        self.dtype = np.dtype(dtype)
        self.inertia = effects.mass > 0
        self.dt = dt_frac * stable_dt(p, effects.mass)
        self.threshold = p.eps_c * p.d
        self.mu = effects.mass / p.eta
        self._rng = np.random.default_rng(effects.disorder_seed)
        self.disorder = effects.disorder_width > 0
        if window is None:
            columns = p.columns
        else:
            behind, ahead, chunk = window.columns(p)
            columns = max(behind + ahead + chunk, p.crack_cols + ahead + 1)
            self._behind, self._chunk = behind, chunk
        # a windowed run models an unbounded strip: it never reaches a far edge
        self._windowed = window is not None
        thresholds = self._thresholds(columns) if self.disorder else None
        self.state = initial_state(p, columns=columns, dtype=self.dtype,
                                   inertia=self.inertia, thresholds=thresholds, flaw=flaw)
        if thresholds is not None:
            self.state.ths[0] = self.state.ths[-1] = self.threshold
        self._ev = np.zeros((event_capacity, K.EVENT_FIELDS))
        self._events: list[np.ndarray] = []
        self.steps = 0

    # -- effects ----------------------------------------------------------
    def _thresholds(self, columns: int):
        """Per-bond thresholds, uniform in threshold*(1 +- width), seeded."""
        shape = (columns + 2, self.p.n + 1)
        w = self.effects.disorder_width
        draw = lambda: self.threshold * (1.0 + w * self._rng.uniform(-1, 1, shape))  # noqa: E731
        return draw(), draw()

    # -- observation --------------------------------------------------------
    @property
    def t(self) -> float:
        return self.state.t

    @property
    def tip_count(self) -> int:
        return self.state.tip_count

    @property
    def x_tip(self) -> float:
        return self.tip_count * self.p.d

    @property
    def breaks(self) -> tuple[int, int]:
        return int(self.state.ist[K.NSTRETCH]), int(self.state.ist[K.NSHEAR])

    @property
    def completed(self) -> bool:
        return not self._windowed and self.tip_count >= self.p.columns

    def events(self) -> np.ndarray:
        """All break events so far: rows (t, kind, column, row, tip_count)."""
        self._drain()
        if not self._events:
            return np.zeros((0, K.EVENT_FIELDS))
        if len(self._events) > 1:
            self._events = [np.concatenate(self._events)]
        return self._events[0]

    def _drain(self) -> None:
        k = int(self.state.ist[K.NEV])
        if k:
            self._events.append(self._ev[:k].copy())
            self.state.ist[K.NEV] = 0

    # -- control -------------------------------------------------------------
    def set_eps0(self, eps0: float) -> None:
        """Move the grips to a new strain; the crack responds from its state."""
        set_grip_strain(self.state, eps0)

    def advance(self, *, max_steps: int = 1 << 62, t_stop: float = math.inf,
                tip_stop: int | None = None, stop_on_tip: bool = False) -> int:
        """Run the compiled loop until one of the limits; returns a STOP_* code."""
        s, eff = self.state, self.effects
        target = tip_stop if tip_stop is not None else (
            1 << 62 if self._windowed else self.p.columns)
        taken = 0
        while True:
            local_stop = target
            if self._windowed:
                local_stop = min(target, s.col_offset + self._behind + self._chunk)
            code, steps = K.advance(
                s.buf, s.vbuf, s.ws, s.wh, s.ths, s.thh, self.threshold,
                self.p.k / self.p.eta, self.dt, self.mu, self.p.crack_row,
                s.ist, s.fst, s.flags, self._ev, s.col_offset,
                max_steps - taken, t_stop, local_stop, stop_on_tip,
                eff.shear_breaks, eff.all_bonds, self.disorder, self.inertia)
            taken += steps
            self.steps += steps
            if code == K.STOP_EVENTS_FULL:
                self._drain()
                continue
            if code == K.STOP_TIP and self._windowed and self.tip_count < target:
                self._shift()
                continue
            return code

    def _shift(self) -> None:
        s = self.state
        shift = s.ist[K.TIP] - 1 - self._behind
        if shift <= 0:
            return
        new = None
        if self.disorder:
            new = self._thresholds(shift)
            new = tuple(a[1:-1] for a in new)
        shift_window(s, int(shift), new)


def stable_dt(p: RunParams, mass: float = 0.0) -> float:
    """Largest stable step: eta/(4k) overdamped; with mass m the root of
    8k dt^2 - 2 eta dt - 4 m = 0 (semi-implicit update, see docs/physics.md)."""
    if mass <= 0:
        return p.euler_dt_max
    return (p.eta + math.sqrt(p.eta**2 + 32.0 * p.k * mass)) / (8.0 * p.k)
