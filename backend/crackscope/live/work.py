"""The simulation thread's work between looks at the controls (mixed into
``LiveSession``): compiled chunks of about ``CHUNK_TARGET`` seconds, the break events
they leave (tip moves, ligaments, breaks sent in batches) and the rules that stop a
run whose tip stays put: arrested, or shattered when the lattice broke off the crack
line.  No chunk runs past the time such a rule is due, so a stop comes at the first
step its rule holds, and the stats and frame that follow it show that instant."""

from __future__ import annotations

import numpy as np

from .. import kernels as K
from ..observers.tip import ligament_jumps, tip_moves
from ..run import ARREST_RELAXATION_TIMES
from ..stepper import Simulation
from . import messages as M
from .output import PROFILE_EVERY

CHUNK_TARGET = 0.008      # s of compiled work between looks at the controls
BREAKS_FLUSH = 2000       # breaks per batch at most


def take_events(sim: Simulation) -> np.ndarray:
    """Break events since the last call (and forget them: a live run is endless)."""
    ev = sim.events()
    sim._events.clear()  # the Simulation keeps every event; a live session must not
    return ev


class Work:
    """Chunks, their events and the stop rules of a ``LiveSession``."""

    def _work(self) -> None:
        sim = self.sim
        stepping = self.step_left > 0
        t0 = self.clock()
        code = sim.advance(max_steps=self._chunk, t_stop=self._stop_due(), stop_on_tip=stepping)
        el = self.clock() - t0
        self._steps_rate = 0.8 * self._steps_rate + 0.2 * (self._chunk / max(el, 1e-9))
        if el > 0:
            self._chunk = int(min(max(self._chunk * min(CHUNK_TARGET / el, 4.0), 1), 1 << 20))
        self._events()
        if self.ctl is not None and self.ctl.look():
            self.segment.restart(sim.t, sim.x_tip)
        if code == K.STOP_AHEAD:  # a branch ran ahead of the tip, further than the window follows
            self._shatter(sim.t - self.segment.t_last_tip)
            return
        if code == K.STOP_NONFINITE:
            self._stop("stopped", "non_finite", f"non-finite displacement at t/τ = "
                       f"{self._over_tau(sim.t)}")
            return
        if stepping and (code == K.STOP_TIP_BREAK or self.clock() > self.step_deadline):
            self.step_left -= 1 if code == K.STOP_TIP_BREAK else self.step_left
            self._force_frame = self._force_frame or self.step_left == 0
        idle = sim.t - self.segment.t_last_tip
        verdict = self.off_line.verdict(sim.x_tip, idle, self.stall_after, self._arrest_after())
        if verdict is not None:
            (self._shatter if verdict == "shattered" else self._arrest)(idle)
            return
        now = self.clock()
        if self.state == "running" and now - self._last_profile >= PROFILE_EVERY:
            self._last_profile = now
            self._profile()
        if self.speed < 1.0:
            self._slow_down(el * (1.0 / self.speed - 1.0))

    def _arrest_after(self) -> float:
        return ARREST_RELAXATION_TIMES * self.p.relaxation_time

    def _stop_due(self) -> float:
        """The simulated time at which a still tip stops the run: no advance goes past it,
        so the stop comes at the first step its rule holds."""
        return self.segment.t_last_tip + self.off_line.idle_allowed(
            self.sim.x_tip, self.stall_after, self._arrest_after())

    def _arrest(self, idle: float) -> None:
        self.segment.refit()
        self.state = "arrested"
        self._point(final=True)
        since = self.sim.t - idle
        relax = f"{'' if ARREST_RELAXATION_TIMES == 1 else f'{ARREST_RELAXATION_TIMES:g} × '}" \
            f"the strip's relaxation time"
        self._stop("arrested", "arrested", (
            f"at t/τ = {self._over_tau(self.sim.t)} the tip had not moved since "
            f"{'the start' if since <= 0 else f't/τ = {self._over_tau(since)}'}, for {relax} "
            f"({self._over_tau(ARREST_RELAXATION_TIMES * self.p.relaxation_time)} τ, "
            f"τ = η/E): the crack arrested at G/G0 = {self.p.G_over_G0:.4g} (lower bound "
            f"2.4 d/L = {self.p.lower_bound_G_over_G0():.4g})"), idle)

    def _shatter(self, idle: float) -> None:
        """Bonds broke off the crack line: no V-G point, the stop says what and where."""
        self._stop("stopped", "shattered", (
            f"the lattice broke off the crack line at G/G0 = {self.p.G_over_G0:.4g}: "
            f"{self.off_line.describe(self.sim.x_tip)}, where it stayed for "
            f"t/τ = {self._over_tau(idle)} until t/τ = {self._over_tau(self.sim.t)}"), idle)

    def _stop(self, state: str, reason: str, message: str, idle: float | None = None) -> None:
        """End the run now: the stop, then stats and a frame of the same instant."""
        self.state, self.step_left = state, 0
        self.segment.steady = False
        self._flush_breaks()
        self._send(M.Stopped(reason=reason, message=message, t=self.sim.t, idle=idle))
        self._stats(self.clock())
        self._force_frame = True

    def _over_tau(self, t: float) -> str:
        """A time in units of τ = η/E, written as the page writes its t/τ read-out."""
        return M.as_page_writes(t * self.p.E / self.p.eta)

    def _slow_down(self, pause: float) -> None:
        """Sleep ``pause`` seconds (at most 0.5), but wake for a control message."""
        msg = self.controls.get(timeout=min(pause, 0.5))
        if msg is not None:
            self._handle(msg)

    def _events(self) -> None:
        ev = take_events(self.sim)
        if not len(ev):
            return
        self.off_line.add(ev)
        self._ligaments(ev)
        t, tips = tip_moves(ev, self._prev_tip)
        if len(t):
            self.segment.add(t.copy(), tips * self.p.d)
            self._prev_tip = int(tips[-1])
            self.off_line.forget_behind(self.sim.x_tip)
        rows = ev[:, [K.EV_T, K.EV_KIND, K.EV_COL, K.EV_ROW, K.EV_TIP]]
        self._breaks.extend(rows.tolist())
        if len(self._breaks) >= BREAKS_FLUSH:
            self._flush_breaks()

    def _ligaments(self, ev: np.ndarray) -> None:
        t, first, broke = ligament_jumps(ev, self._prev_tip, self.p.crack_row)
        if not len(t):
            return
        d = self.p.d
        bonds = int(np.sum(broke - first))
        self._send(M.Ligament(t=float(t[-1]), jumps=len(t), bonds=bonds,
                              x_from=float(first.min()) * d, x_to=float(broke.max()) * d,
                              message=(
            f"the tip passed {bonds} intact crack-layer bond(s) between x = "
            f"{first.min() * d:g} and {broke.max() * d:g}: a ligament left behind it")))

    def _flush_breaks(self) -> None:
        while self._breaks:
            batch, self._breaks = self._breaks[:BREAKS_FLUSH], self._breaks[BREAKS_FLUSH:]
            self._send(M.Breaks(items=batch))

