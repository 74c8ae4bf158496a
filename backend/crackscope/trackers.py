"""Trackers: what a Simulation's run loop calls between its compiled chunks.

``Simulation.run(trackers, ...)`` advances the lattice in compiled chunks and hands
each chunk (its kernel stop code and its break events) to every tracker in the order
given; the first tracker that returns a ``Stop`` ends the run.  Before a chunk a
tracker may bound it: ``horizon`` is a simulated time no chunk passes (a rule due at a
time then stops the run at the first step it holds, whatever the chunks), and
``tip_horizon`` a tip count.  The batch run (``run.run_point``) and the live session
compose the same trackers: each stop rule has this one implementation.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Iterable

import numpy as np

from . import kernels as K
from .observers.tip import NO_FIT, SpeedFit, fit_speed, is_steady, tip_history, tip_moves
from .starts import steady_speed
from .steperror import OffLineBreaks

#: The arrest rule (``arrest_time``, docs/physics.md): at most this many strip relaxation
#: times (L/d)^2 eta/k without a tip move; below the lower bound this many bonds at the
#: slowest speed the model allows, V_MIN_D_OVER_L (d/L) V0 (below the slowest steady crack
#: measured); above it this many steady break intervals d/V, and this many bead times eta/k.
ARREST_RELAXATION_TIMES = 1.0
ARREST_BELOW_BOUND_BONDS = 3.0
V_MIN_D_OVER_L = 0.1
ARREST_STEADY_BREAKS = 5.0
ARREST_BEAD_TIMES = 20.0
#: A windowed run (an unbounded strip) ends after this much tip path, in L,
#: if it has not become steady: stop reason "limit", said in the message.
MAX_PATH_L = 48.0
#: Progress reports at most this often (seconds).
PROGRESS_EVERY_S = 0.2


@dataclass(frozen=True)
class Chunk:
    """One call of the compiled loop, as the trackers see it."""

    code: int              # the kernel's STOP_* code
    events: np.ndarray     # the break events it made (rows of kernels.EV_*)
    steps: int


@dataclass(frozen=True)
class Stop:
    """Why a run ended: a ``run.STOP_REASONS`` entry (or ``cancelled``)."""

    reason: str
    message: str = ""
    idle: float | None = None  # how long the tip had stayed put (arrest, shatter)


class Tracker:
    """Looks at a run between chunks; ``after`` returns a Stop to end it."""

    def horizon(self, sim) -> float:
        return math.inf

    def tip_horizon(self, sim) -> float:
        return math.inf

    def after(self, sim, chunk: Chunk) -> Stop | None:
        return None


def notify(trackers: Iterable[Tracker], sim, chunk: Chunk) -> Stop | None:
    """Hand ``chunk`` to each tracker in turn; the first Stop ends the round."""
    for tr in trackers:
        stop = tr.after(sim, chunk)
        if stop is not None:
            return stop
    return None


class EventLog(Tracker):
    """Every break event of the run (the batch run fits its whole tip path)."""

    def __init__(self):
        self._parts: list[np.ndarray] = []

    def after(self, sim, chunk: Chunk) -> None:
        if len(chunk.events):
            self._parts.append(chunk.events)

    def events(self) -> np.ndarray:
        if not self._parts:
            return np.zeros((0, K.EVENT_FIELDS))
        if len(self._parts) > 1:
            self._parts = [np.concatenate(self._parts)]
        return self._parts[0]


class NonFinite(Tracker):
    """A displacement that is no longer finite ends the run."""

    def after(self, sim, chunk: Chunk) -> Stop | None:
        if chunk.code == K.STOP_NONFINITE:
            return Stop("non_finite", f"non-finite displacement at t={sim.t:.6g}")
        return None


def arrest_time(p, *, moved: bool) -> tuple[float, str]:
    """How long a tip may stay put before the run is arrested, and the rule that set
    it: ``below_bound`` (no steady crack: ``starts.steady_speed`` V = 0); ``steady_breaks``
    above it once the tip has ``moved`` since the start or the last change of eps0 (a
    steady crack is never called arrested); else ``relaxation`` (a homogeneous start, or
    a field scaled down by a change of eps0, rebuilds its concentration over that time)."""
    relax = ARREST_RELAXATION_TIMES * p.relaxation_time
    rule, due, (_, V) = "relaxation", relax, steady_speed(p)
    if V <= 0:
        rule, due = "below_bound", ARREST_BELOW_BOUND_BONDS * p.L / (V_MIN_D_OVER_L * p.V0)
    elif moved and math.isfinite(V):
        rule, due = "steady_breaks", max(ARREST_STEADY_BREAKS * p.d / V,
                                         ARREST_BEAD_TIMES * p.eta / p.k)
    return (due, rule) if due < relax else (relax, "relaxation")


class TipStops(Tracker):
    """Arrest and shatter: a tip idle for ``arrest_time`` is arrested; one idle for
    ``stall_after`` after the lattice broke off its line (or that has ``OffLineBreaks.limit``
    bonds off it, or a branch ahead the window cannot follow) has shattered.  With
    ``forget_behind`` (an endless live run) damage the tip has left an L behind is
    forgotten.  Where ``arrest_time`` shortens at the tip's first move since the start
    or a change of eps0, a chunk ends at that move (the stop comes at the step due)."""

    def __init__(self, p, *, stall_after: float = math.inf, forget_behind: bool = False,
                 t_last_tip: float = 0.0):
        self.off_line = OffLineBreaks(p)
        self.stall_after, self.forget_behind = stall_after, forget_behind
        self.t_last_tip, self.tip = t_last_tip, p.crack_cols
        self._rule(p, moved=False)

    def restart(self, p, t: float, stall_after: float) -> None:
        """A new eps0 at time ``t``: the tip's idle time counts from here (the damage
        is the lattice's and stays)."""
        self._rule(p, moved=False)
        self.stall_after, self.t_last_tip = stall_after, t

    def _rule(self, p, *, moved: bool) -> None:
        self.p = p
        self.arrest_after, self.arrest_rule = arrest_time(p, moved=moved)
        self.shortens_at_move = not moved and arrest_time(p, moved=True)[0] < self.arrest_after

    def tip_horizon(self, sim) -> float:
        return sim.tip_count + 1 if self.shortens_at_move else math.inf

    def _allowed(self, sim) -> float:
        return self.off_line.idle_allowed(sim.x_tip, self.stall_after, self.arrest_after)

    def horizon(self, sim) -> float:
        return self.t_last_tip + self._allowed(sim)

    def after(self, sim, chunk: Chunk) -> Stop | None:
        ev = chunk.events
        self.off_line.add(ev)
        t, tips = tip_moves(ev, self.tip)
        if len(t):
            if self.shortens_at_move:
                self._rule(self.p, moved=True)
            self.t_last_tip, self.tip = float(t[-1]), int(tips[-1])
            if self.forget_behind:
                self.off_line.forget_behind(sim.x_tip)
        idle = sim.t - self.t_last_tip
        if sim.t >= self.horizon(sim):  # the chunk ended at the horizon: the rule is due
            idle = max(idle, self._allowed(sim))
        verdict = "shattered" if chunk.code == K.STOP_AHEAD else self.off_line.verdict(
            sim.x_tip, idle, self.stall_after, self.arrest_after)
        if verdict is None:
            return None
        message = self.off_line.describe(sim.x_tip) if verdict == "shattered" else ""
        return Stop(verdict, message, sim.t - self.t_last_tip)


class PathEnd(Tracker):
    """The end of the path: a full strip completed, ``max_tip`` reached, or
    ``MAX_PATH_L`` of a windowed run's tip path without a steady state (``limit``)."""

    def __init__(self, p, *, windowed: bool, max_tip: int | None = None):
        self.end_tip = max_tip if max_tip is not None else (math.inf if windowed else p.columns)
        self.path_end = p.crack_cols + MAX_PATH_L * p.n if windowed else math.inf

    def tip_horizon(self, sim) -> float:
        return self.end_tip

    def after(self, sim, chunk: Chunk) -> Stop | None:
        if sim.completed:
            return Stop("completed")
        if sim.tip_count >= self.end_tip:
            return Stop("limit")
        if sim.tip_count >= self.path_end:
            return Stop("limit", f"no steady state within {MAX_PATH_L:g} L of tip path")
        return None


class TipLooks(Tracker):
    """Ends a chunk at least every ``sites`` of tip path: the step controller and the
    fit look that often."""

    def __init__(self, sites: int):
        self.sites = max(1, int(sites))

    def tip_horizon(self, sim) -> float:
        return sim.tip_count + self.sites


class FollowStep(Tracker):
    """The step follows the crack (``StepController.look``); each of ``on_change``
    hears of a change of step."""

    def __init__(self, ctl, on_change: Iterable[Callable] = ()):
        self.ctl = ctl
        self.on_change = list(on_change)

    def after(self, sim, chunk: Chunk) -> None:
        if self.ctl.look():
            for f in self.on_change:
                f(sim)


class SteadyFit(Tracker):
    """The tip fit and its steadiness test: once 8 blocks of path are run (since the
    start or the last change of step), V is fitted every half block of tip path, and
    a steady V (``observers.tip.is_steady`` at ``tol``) stops the run."""

    def __init__(self, p, log: EventLog, *, block: float, tol: float | None,
                 x_max: float = math.inf):
        self.p, self.log, self.block, self.tol, self.x_max = p, log, block, tol, x_max
        self.fit_from = 0.0
        self.fit: SpeedFit = NO_FIT
        self.next_fit_tip = p.crack_cols + 8 * block / p.d

    def restart(self, sim) -> None:
        """The step changed: V is fitted from here on, at one step."""
        self.fit_from = sim.t
        self.next_fit_tip = sim.tip_count + 8 * self.block / self.p.d

    def history(self, *, since_step: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """(t, x_tip) of the run, since the last change of step with ``since_step``."""
        t, x = tip_history(self.log.events(), self.p.crack_cols, self.p.d)
        if not since_step or self.fit_from <= 0:
            return t, x
        i = int(np.searchsorted(t, self.fit_from))
        return t[i:], x[i:]

    def refit(self, *, since_step: bool = True) -> SpeedFit:
        self.fit = fit_speed(*self.history(since_step=since_step), block=self.block,
                             x_max=self.x_max)
        return self.fit

    def after(self, sim, chunk: Chunk) -> Stop | None:
        if self.tol is None or sim.tip_count < self.next_fit_tip:
            return None
        self.next_fit_tip = sim.tip_count + 0.5 * self.block / self.p.d
        return Stop("steady") if is_steady(self.refit(), self.tol) else None


class Budget(Tracker):
    """What a run may spend: simulated time (``limit`` with ``message``), steps and
    wall seconds (``limit``), and a ``cancel`` callback (``cancelled``)."""

    def __init__(self, *, sim_time: float = math.inf, message: str = "",
                 steps: int | None = None, wall_s: float | None = None,
                 cancel: Callable[[], bool] | None = None,
                 clock: Callable[[], float] = time.perf_counter):
        self.sim_time, self.message = sim_time, message
        self.steps, self.wall_s, self.cancel, self.clock = steps, wall_s, cancel, clock
        self.began = clock()

    def after(self, sim, chunk: Chunk) -> Stop | None:
        if sim.t >= self.sim_time:
            return Stop("limit", self.message)
        if self.steps is not None and sim.steps >= self.steps:
            return Stop("limit", f"stopped at the budget of {self.steps} steps")
        if self.wall_s is not None and self.clock() - self.began >= self.wall_s:
            return Stop("limit", f"stopped at the budget of {self.wall_s:g} wall seconds")
        if self.cancel is not None and self.cancel():
            return Stop("cancelled")
        return None


class Progress(Tracker):
    """Reports ``fraction(sim)`` to ``report`` at most every ``every_s`` seconds."""

    def __init__(self, report: Callable[[float], None], fraction: Callable[[object], float],
                 every_s: float = PROGRESS_EVERY_S):
        self.report, self.fraction, self.every_s = report, fraction, every_s
        self.shown = -math.inf

    def after(self, sim, chunk: Chunk) -> None:
        now = time.perf_counter()
        if now - self.shown > self.every_s:
            self.shown = now
            self.report(self.fraction(sim))
