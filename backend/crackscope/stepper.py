"""Simulation: owns a LatticeState and advances it with the compiled loop.

Python runs only between calls of the compiled loop: to drain break events,
to shift the moving window, and to hand control back to observers.
"""

from __future__ import annotations

import functools
import math
import time

import numpy as np

from . import kernels as K
from .effects import Effects, reduced_stable_step, stable_dt
from .footprint import check_memory, check_numbers, state_columns
from .lattice import (LatticeState, elastic_energy, initial_state, reaches_the_crack,
                      rescale_strain, shift_window)
from .params import RunParams
from .starts import StartField, cached_start_field, check_start, in_equilibrium_below_threshold
from .threads import ThreadPicker, running_on
from .trackers import Chunk, Stop, Tracker, notify
from .window import Window

__all__ = ["Effects", "Simulation", "Window", "reduced_stable_step", "stable_dt", "tick_rate"]


class Simulation:
    """One running lattice.  ``advance`` returns a kernel stop code; ``run`` advances in
    chunks under trackers (``trackers.py``).  It owns its state: ``set_eps0`` and
    ``set_step`` change it between chunks, ``drain_events`` takes its break events, and
    ``state`` and ``p`` are for reading."""

    def __init__(self, p: RunParams, *, dt_frac: float = 0.5, dtype=np.float64,
                 effects: Effects = Effects(), window: Window | None = None,
                 event_capacity: int = 4096, flaw=None, memory_budget: float | None = None,
                 start: str = "homogeneous", pick_threads: bool = True):
        _check_start(dt_frac, start, flaw, effects)
        self._p = p
        self.effects = effects
        self.window = window
        self.dtype = np.dtype(dtype)
        self.inertia = effects.mass > 0
        # the reduced step h k/eta is fixed first and exactly, then dt from it,
        # so that runs related by the exact symmetries step identically
        self.hc = dt_frac * reduced_stable_step(p, effects.mass)
        self.dt = self.hc * p.eta / p.k
        self.threshold = p.eps_c * p.d
        self.mu = effects.mass / p.eta
        self._rng = np.random.default_rng(effects.disorder_seed)
        self.disorder = effects.disorder_width > 0
        check_numbers(p, self.dtype, self.hc)
        check_memory(p, dtype=self.dtype, effects=effects, window=window,
                     event_capacity=event_capacity, budget=memory_budget, start=start)
        columns = state_columns(p, window, start)
        offset, flaw = self._place_window(start, flaw)
        thresholds = self._thresholds(columns) if self.disorder else None
        self._state = initial_state(p, columns=columns, dtype=self.dtype,
                                    inertia=self.inertia, thresholds=thresholds, flaw=flaw)
        self.state.col_offset = offset
        if thresholds is not None:
            self.state.ths[0] = self.state.ths[-1] = self.threshold
        self.start = start
        #: the field a ``steady`` or ``relaxed`` start began from (None: homogeneous)
        self.start_field: StartField | None = None
        if start != "homogeneous":
            self.start_field = cached_start_field(p, start, columns, p.crack_cols - offset)
            self.state.buf[:, 1:-1, :] = self.start_field.u
        self._threads = ThreadPicker(self.state.buf[0].size, pick=pick_threads)
        # no step has been taken yet: a bond at threshold at t = 0 breaks at t = 0
        self.state.fst[K.HPREV] = 0.0
        self._ev = np.zeros((event_capacity, K.EVENT_FIELDS))
        self._events: list[np.ndarray] = []
        self.steps = 0
        # energy budget: D and B accumulate in the compiled loop; the grips'
        # work and the window's exchange are added here, where they happen
        self.est = np.zeros(K.ENERGY_FIELDS)
        self.work_grips = 0.0
        self.work_window = 0.0
        self.energy0 = self.mechanical_energy() if effects.energy else math.nan

    def _place_window(self, start: str, flaw):
        """The window's columns behind and ahead, and where it begins: (offset, flaw)."""
        p, window = self._p, self.window
        # a windowed run models an unbounded strip: it never reaches a far edge
        self._windowed = window is not None
        if window is None:
            return 0, flaw
        behind, ahead, chunk = window.columns(p)
        self._behind, self._chunk = behind, chunk
        # a break this far past the shift line, the tip behind it, is one the
        # window cannot follow (a branch ahead of the tip): the advance stops
        self._front_margin = chunk + max(1, ahead // 2)
        if start == "homogeneous":
            return 0, flaw
        # the start holds the steady crack: the window begins in place around the
        # tip (the homogeneous start needs the whole initial crack to build its field)
        offset = max(0, p.crack_cols - behind)
        return offset, (0, p.crack_cols - offset)

    # -- effects ----------------------------------------------------------
    def _thresholds(self, columns: int):
        """Per-bond thresholds, uniform in threshold*(1 +- width), seeded."""
        shape = (columns + 2, self.p.n + 1)
        w = self.effects.disorder_width
        draw = lambda: self.threshold * (1.0 + w * self._rng.uniform(-1, 1, shape))  # noqa: E731
        return draw(), draw()

    # -- observation --------------------------------------------------------
    @property
    def p(self) -> RunParams:
        """The run's parameters (``set_eps0`` changes their eps0)."""
        return self._p

    @property
    def state(self) -> LatticeState:
        """The lattice's arrays, for reading (observers, frames)."""
        return self._state

    @property
    def beads(self) -> int:
        """Beads of the lattice held (one buffer): the work of one step."""
        return self._state.buf[0].size

    @property
    def columns_held(self) -> int:
        """Columns of the lattice held (the moving window's, or the strip's)."""
        return self._state.nc

    def in_equilibrium(self) -> bool:
        """A static start with no bond at threshold (``starts.in_equilibrium_below_threshold``):
        nothing will ever break."""
        s = self._state
        return not self.disorder and in_equilibrium_below_threshold(
            self.start_field, s.ws, s.wh, s.u, self.threshold)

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
    def elastic_energy(self) -> float:
        """U: k/2 times the sum of squared elongations of the intact bonds."""
        return elastic_energy(self.state, self.p.k)

    @property
    def kinetic_energy(self) -> float:
        """K: m/2 times the sum of squared bead velocities (0 without inertia)."""
        if not self.inertia:
            return 0.0
        v = self.state.vbuf[self.state.ist[K.CUR], 1:-1, 1:-1].astype(np.float64)
        return 0.5 * self.effects.mass * float(np.sum(v * v))

    def mechanical_energy(self) -> float:
        return self.elastic_energy + self.kinetic_energy

    @property
    def dissipated(self) -> float:
        """D: cumulative viscous dissipation (with ``Effects(energy=True)``)."""
        return float(self.est[K.E_DISS])

    @property
    def broken_energy(self) -> float:
        """B: elastic energy the broken bonds held at their break instants."""
        return float(self.est[K.E_BROKEN])

    @property
    def work(self) -> float:
        """W: work of the grips plus the energy a moving window brought in."""
        return self.work_grips + self.work_window

    def profile(self) -> dict:
        """Wall seconds spent in the compiled loop so far: all of it, the
        accepted sweeps (parallel), the steps with a break (the dropped sweep,
        the crossing search, the interpolation and the rest of the step), and of
        those the serial part (the crossing search and the bookkeeping)."""
        f, hz = self.state.fst, tick_rate()
        return {"compiled_s": f[K.T_ALL] / hz, "sweep_s": f[K.T_SWEEP] / hz,
                "break_s": f[K.T_BREAK] / hz, "break_serial_s": f[K.T_SERIAL] / hz,
                "steps_fewer_threads": self._threads.steps_on_fewer,
                "thread_probes": self._threads.probes}

    @property
    def threads(self) -> int:
        """Threads the kernels ran most of the steps on (before any: the most they may)."""
        return self._threads.most_used

    @property
    def completed(self) -> bool:
        return not self._windowed and self.tip_count >= self.p.columns

    def events(self) -> np.ndarray:
        """The break events since the last ``drain_events`` (all of them, if none):
        rows (t, kind, column, row, tip_count)."""
        self._drain()
        if not self._events:
            return np.zeros((0, K.EVENT_FIELDS))
        if len(self._events) > 1:
            self._events = [np.concatenate(self._events)]
        return self._events[0]

    def drain_events(self) -> np.ndarray:
        """The break events since the last call, forgotten here (a run's trackers keep
        what they need: an endless live run must not keep them all)."""
        ev = self.events()
        self._events = []
        return ev

    def _drain(self) -> None:
        k = int(self.state.ist[K.NEV])
        if k:
            self._events.append(self._ev[:k].copy())
            self.state.ist[K.NEV] = 0

    # -- control -------------------------------------------------------------
    def set_eps0(self, eps0: float) -> None:
        """Take the running lattice to applied strain ``eps0``: the whole field (and the
        velocities) scale by eps0/old (``lattice.rescale_strain``), the broken bonds
        stay, and a bond pushed over threshold breaks in the next step.

        The change is instantaneous: the energy it brings (the change of mechanical
        energy) is booked as the grips' work."""
        p = self._p.with_(eps0=eps0)  # validated before the lattice is touched
        if self.effects.energy:
            before = self.mechanical_energy()
        rescale_strain(self._state, eps0)
        self._p = p
        if self.effects.energy:
            self.work_grips += self.mechanical_energy() - before

    def set_step(self, hc: float) -> None:
        """Change the reduced step h k/eta between calls of the compiled loop.

        The last (sub)step's length is kept as a fraction of dt, so it is
        rescaled to keep its true length."""
        if not 0 < hc <= reduced_stable_step(self.p, self.effects.mass):
            raise ValueError(f"reduced step must be in (0, stable], got {hc}")
        self.state.fst[K.HPREV] *= self.hc / hc
        self.hc = hc
        self.dt = hc * self.p.eta / self.p.k

    def advance(self, *, max_steps: int = 1 << 62, t_stop: float = math.inf,
                tip_stop: int | None = None, stop_on_tip: bool = False) -> int:
        """Run the compiled loop until one of the limits; returns a STOP_* code
        (``STOP_AHEAD``: a windowed run broke a bond ahead of the tip, beyond what
        the window can follow; the caller ends the run)."""
        s, eff = self.state, self.effects
        target = tip_stop if tip_stop is not None else (
            1 << 62 if self._windowed else self.p.columns)
        taken = 0
        while True:
            local_stop, front_stop = target, 1 << 62
            if self._windowed:
                local_stop = min(target, s.col_offset + self._behind + self._chunk)
                front_stop = s.col_offset + self._behind + self._front_margin
            threads, began = self._threads.threads, time.perf_counter()
            slot = self._threads.slot_steps(s.buf[0].size)
            steps_now = max_steps - taken if slot is None else min(max_steps - taken, slot)
            with running_on(threads):
                code, steps = K.advance(
                    s.buf, s.vbuf, s.ws, s.wh, s.ths, s.thh, self.threshold,
                    self.hc, self.dt, self.mu, self.p.crack_row,
                    s.ist, s.fst, s.flags, self._ev, s.col_offset,
                    steps_now, t_stop, local_stop, front_stop, stop_on_tip,
                    eff.shear_breaks, eff.all_bonds, self.disorder, self.inertia,
                    self.est, self.p.k, self.p.eta, eff.energy)
            self._threads.record(threads, steps, steps * s.buf[0].size,
                                 time.perf_counter() - began)
            taken += steps
            self.steps += steps
            if code == K.STOP_STEPS and taken < max_steps:
                continue  # a probe's slot ended
            if code == K.STOP_EVENTS_FULL:
                self._drain()
                continue
            if code == K.STOP_TIP and self._windowed and self.tip_count < target:
                self._shift()
                continue
            if code == K.STOP_AHEAD and not self._branch_ahead():
                self._drain()  # the kernel stopped before its own check of a full buffer
                continue
            return code

    def run(self, trackers: list[Tracker], *, chunk_steps: int, until: int | None = None,
            stop_on_tip: bool = False) -> Stop | None:
        """Advance in compiled chunks of at most ``chunk_steps`` steps, none past a
        tracker's ``horizon`` or ``tip_horizon``, and hand each chunk to the trackers;
        returns the first Stop one gives, or None once ``until`` steps are taken (None:
        no such limit) or, with ``stop_on_tip``, after the next tip break."""
        taken = 0
        while until is None or taken < until:
            t_stop = min((tr.horizon(self) for tr in trackers), default=math.inf)
            tip = min((tr.tip_horizon(self) for tr in trackers), default=math.inf)
            steps0 = self.steps
            code = self.advance(
                max_steps=chunk_steps if until is None else min(chunk_steps, until - taken),
                t_stop=t_stop, tip_stop=None if tip == math.inf else int(tip),
                stop_on_tip=stop_on_tip)
            chunk = Chunk(code, self.drain_events(), self.steps - steps0)
            taken += chunk.steps
            stop = notify(trackers, self, chunk)
            if stop is not None or code == K.STOP_TIP_BREAK:
                return stop
        return None

    def _branch_ahead(self) -> bool:
        """The break that stopped the advance ahead of the tip is joined to the crack
        (a branch the window cannot follow), not a bond that broke alone."""
        e = self._ev[int(self.state.ist[K.NEV]) - 1]
        col = int(e[K.EV_COL]) + 1 - self.state.col_offset
        return reaches_the_crack(self.state, col, int(e[K.EV_ROW]), int(e[K.EV_KIND]),
                                 self.p.crack_row)

    def _shift(self) -> None:
        s = self.state
        shift = s.ist[K.TIP] - 1 - self._behind
        if shift <= 0:
            return
        new = None
        if self.disorder:
            new = self._thresholds(shift)
            new = tuple(a[1:-1] for a in new)
        if self.effects.energy:
            before = self.mechanical_energy()
        shift_window(s, int(shift), new)
        if self.effects.energy:
            self.work_window += self.mechanical_energy() - before


def _check_start(dt_frac: float, start: str, flaw, effects: Effects) -> None:
    if not 0 < dt_frac <= 1:
        raise ValueError(f"dt_frac must be in (0, 1], got {dt_frac}")
    check_start(start)
    if start != "homogeneous" and flaw is not None:
        raise ValueError(f"start {start!r} needs the initial crack (no flaw)")
    if start == "steady" and effects.mass > 0:
        raise ValueError("start 'steady' is the overdamped travelling wave: it needs mass = 0")


@functools.cache
def tick_rate() -> float:
    """Ticks per second of the compiled loop's clock (measured once, 20 ms)."""
    K.read_ticks()  # load it first: its first call may take longer than the sleep
    k0, t0 = K.read_ticks(), time.perf_counter()
    time.sleep(0.02)
    t1, k1 = time.perf_counter(), K.read_ticks()
    return (k1 - k0) / (t1 - t0)
