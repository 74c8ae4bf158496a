"""The running lattice of a live session: ``LiveRun`` advances it in compiled chunks of
about ``CHUNK_TARGET`` seconds under the engine's trackers (``trackers.py``: the same
non-finite, arrest and shatter rules as a batch run, the step following the crack)
plus the session's own (``LiveFeed``: tip moves to the segment, ligaments, breaks sent
in batches).  No chunk runs past the time a stop rule is due, so a stop comes at the
first step its rule holds, and the stats and frame that follow it show that instant."""

from __future__ import annotations

from typing import Callable

import numpy as np

from .. import kernels as K
from ..accuracy import Accuracy
from ..observers.tip import ligament_jumps, tip_moves
from ..stepcontrol import StepController, prior_speed
from ..steperror import is_step_limited, single_run_sites_per_step, stall_time
from ..stepper import Simulation
from ..trackers import (ARREST_BELOW_BOUND_BONDS, ARREST_RELAXATION_TIMES, ARREST_STEADY_BREAKS,
                        Chunk, FollowStep, NonFinite, Stop, TipStops,
                        Tracker, notify)
from . import messages as M
from .output import LiveOutput
from .segment import Segment

CHUNK_TARGET = 0.008      # s of compiled work between looks at the controls
STEP_TIMEOUT = 2.0        # s a 'step' may take before it gives up


class LiveFeed(Tracker):
    """The session's look at each chunk's breaks: tip moves to the segment, ligaments
    said, break events sent in batches."""

    def __init__(self, run: "LiveRun"):
        self.run = run
        self.tip = run.sim.tip_count
        self.code = K.STOP_STEPS  # the last chunk's kernel code (a 'step' ends on a tip break)

    def after(self, sim, chunk: Chunk) -> None:
        self.code, ev = chunk.code, chunk.events
        if not len(ev):
            return
        self._ligaments(sim, ev)
        t, tips = tip_moves(ev, self.tip)
        if len(t):
            self.run.segment.add(t.copy(), tips * sim.p.d)
            self.tip = int(tips[-1])
        self.run.out.breaks(ev[:, [K.EV_T, K.EV_KIND, K.EV_COL, K.EV_ROW, K.EV_TIP]].tolist())

    def _ligaments(self, sim, ev: np.ndarray) -> None:
        t, first, broke = ligament_jumps(ev, self.tip, sim.p.crack_row)
        if not len(t):
            return
        d = sim.p.d
        bonds = int(np.sum(broke - first))
        self.run.out.send(M.Ligament(
            t=float(t[-1]), jumps=len(t), bonds=bonds, x_from=float(first.min()) * d,
            x_to=float(broke.max()) * d, message=(
                f"the tip passed {bonds} intact crack-layer bond(s) between x = "
                f"{first.min() * d:g} and {broke.max() * d:g}: a ligament left behind it")))

#: How a stop message names the arrest rule that held (``trackers.arrest_time``).
ARREST_RULE_WORDS = {
    "relaxation": ("" if ARREST_RELAXATION_TIMES == 1 else f"{ARREST_RELAXATION_TIMES:g} × ")
    + "the strip's relaxation time",
    "below_bound": "the time in which the slowest crack the model allows breaks "
    f"{ARREST_BELOW_BOUND_BONDS:g} bonds",
    "steady_breaks": f"{ARREST_STEADY_BREAKS:g} break intervals d/V of the steady crack",
}

NO_STEADY_CRACK = ": no steady crack exists below it"


class LiveRun:
    """One live lattice (a start or a reset builds a new one): its segments, its state
    (running | paused | arrested | stopped), stepping by breaks, and its trackers."""

    def __init__(self, sim: Simulation, acc: Accuracy, *, scene: str | None, out: LiveOutput,
                 clock: Callable[[], float], segments: int = 0, paused: bool = False,
                 speed: float = 1.0):
        self.sim, self.acc, self.scene, self.out, self.clock = sim, acc, scene, out, clock
        c = single_run_sites_per_step(acc)
        self.ctl = None if c is None else StepController(
            sim, c, dt_frac=acc.dt_frac, prior_V=prior_speed(sim.p))
        self.state = "paused" if paused else "running"
        self.step_left, self.step_deadline = 0, 0.0
        self.chunk, self.steps_rate = 16, 0.0
        self.speed = speed        # fraction of full speed
        self.segments = segments
        self.segment = self._segment()
        # the lattice's damage outlives a change of eps0: one TipStops for the whole run
        self.tip_stops = TipStops(sim.p, stall_after=self._stall_after(), forget_behind=True,
                                  t_last_tip=sim.t)
        self.feed = LiveFeed(self)
        self.trackers: list[Tracker] = [self.feed, NonFinite(), self.tip_stops]
        if self.ctl is not None:
            self.trackers.append(FollowStep(
                self.ctl, [lambda s: self.segment.restart(s.t, s.x_tip)]))

    @property
    def running(self) -> bool:
        return self.state == "running" or self.step_left > 0

    def _stall_after(self) -> float:
        return stall_time(self.sim.p, prior_speed(self.sim.p))

    def _segment(self) -> Segment:
        self.segments += 1
        self.out.new_segment()
        return Segment(self.segments, self.sim.p, self.sim.t, self.sim.x_tip,
                       self.acc.steady_tol)

    def step_of(self, V: float) -> dict:
        """The tip advance per step of a point at V, and whether the step may set it."""
        s = V * self.sim.dt / self.sim.p.d
        return {"sites_per_step": s, "step_limited": is_step_limited(s, self.acc)}

    def horizon(self) -> float:
        """The simulated time at which a still tip stops the run."""
        return self.tip_stops.horizon(self.sim)

    # -- segments: one eps0 held steady, one V-G point ------------------------
    def end_segment(self) -> None:
        if self.segment.steady or self.state == "arrested":
            self.segment.refit()
            self.out.point(self, final=True)

    def set_eps0(self, eps0: float) -> None:
        self.end_segment()
        self.sim.set_eps0(eps0)
        if self.ctl is not None:  # the bonds pushed over threshold break at the new speed's step
            self.ctl.expect(prior_speed(self.sim.p))
        if self.state == "arrested":
            self.state = "running"
        self.segment = self._segment()
        self.tip_stops.restart(self.sim.p, self.sim.t, self._stall_after())

    # -- the work between looks at the controls ---------------------------------
    def work(self, slow_down: Callable[[float], None]) -> None:
        """One chunk; ``slow_down(s)`` waits ``s`` seconds (a speed below 1)."""
        stepping = self.step_left > 0
        t0 = self.clock()
        stop = self.sim.run(self.trackers, chunk_steps=self.chunk, until=self.chunk,
                            stop_on_tip=stepping)
        el = self.clock() - t0
        self.steps_rate = 0.8 * self.steps_rate + 0.2 * (self.chunk / max(el, 1e-9))
        if el > 0:
            self.chunk = int(min(max(self.chunk * min(CHUNK_TARGET / el, 4.0), 1), 1 << 20))
        if stop is not None:
            self.end(stop)
            return
        if stepping:
            broke = self.feed.code == K.STOP_TIP_BREAK
            if broke or self.clock() > self.step_deadline:
                self.step_left -= 1 if broke else self.step_left
                self.out.force_frame = self.out.force_frame or self.step_left == 0
        if self.out.profile_due(self, self.clock()):
            self.out.profile(self)
        if self.speed < 1.0:
            slow_down(el * (1.0 / self.speed - 1.0))

    def take_events(self) -> None:
        """Hand the events of an advance made outside ``work`` (a profile) to the trackers."""
        stop = notify(self.trackers, self.sim, Chunk(K.STOP_STEPS, self.sim.drain_events(), 0))
        if stop is not None:
            self.end(stop)

    # -- stops --------------------------------------------------------------------
    def end(self, stop: Stop) -> None:
        """End the run now: a point for an arrest, the stop, then stats and a frame of
        the same instant."""
        if stop.reason == "arrested":
            self.segment.refit()
            self.state = "arrested"
            self.out.point(self, final=True)
        else:
            self.state = "stopped"
        self.step_left = 0
        self.segment.steady = False
        self.out.flush_breaks()
        self.out.send(M.Stopped(reason=stop.reason, message=self._explain(stop), t=self.sim.t,
                                idle=stop.idle))
        self.out.stats(self, self.clock())
        self.out.force_frame = True

    def _explain(self, stop: Stop) -> str:
        p, t, idle = self.sim.p, self.sim.t, stop.idle
        if stop.reason == "non_finite":
            return f"non-finite displacement at t/τ = {self._over_tau(t)}"
        if stop.reason == "shattered":
            return (f"the lattice broke off the crack line at G/G0 = {p.G_over_G0:.4g}: "
                    f"{stop.message}, where it stayed for t/τ = {self._over_tau(idle)} until "
                    f"t/τ = {self._over_tau(t)}")
        since = t - idle
        relax = ARREST_RULE_WORDS[self.tip_stops.arrest_rule]
        below = self.tip_stops.arrest_rule == "below_bound"
        return (f"at t/τ = {self._over_tau(t)} the tip had not moved since "
                f"{'the start' if since <= 0 else f't/τ = {self._over_tau(since)}'}, for {relax} "
                f"({self._over_tau(self.tip_stops.arrest_after)} τ, τ = η/E): the crack "
                f"arrested at G/G0 = {p.G_over_G0:.4g} (lower bound 2.4 d/L = "
                f"{p.lower_bound_G_over_G0():.4g}{NO_STEADY_CRACK if below else ''})")

    def _over_tau(self, t: float) -> str:
        """A time in units of τ = η/E, written as the page writes its t/τ read-out."""
        return M.as_page_writes(t * self.sim.p.E / self.sim.p.eta)
