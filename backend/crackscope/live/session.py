"""A live session: one running lattice streamed to one client.

The simulation runs in its own thread (the compiled kernels release the GIL);
the event loop only moves messages through the session's ``Outbox``.  Frames
are made at most ``frame_rate`` times a second and only while the reader wants one
(``Outbox.frame_wanted``: a page that has not drawn its last frames gets none made in
vain; with ``hold_s`` the run itself waits for such a page, so it computes about one
frame period per frame drawn instead of spinning ahead of what is seen), and at once
after a control message, so a changed ``eps0`` shows in the next frame.  The
simulation thread (and the OpenMP workers it starts) runs at a lower priority
(``nice``) than the server's sockets and anything else niced alike.  Live runs always
use a moving window: the lattice is an unbounded strip and a live run never stops at
an edge.
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from typing import Callable

import numpy as np

from .. import kernels as K
from ..accuracy import Accuracy
from ..observers.frames import (FLAG_ARRESTED, FLAG_PAUSED, LabWindow, Viewport, encode_frame,
                                encode_frames)
from ..observers.shape import live_profile
from ..observers.tip import ligament_jumps, tip_moves
from ..params import RunParams
from ..run import ARREST_RELAXATION_TIMES
from ..steperror import OffLineBreaks
from ..stepcontrol import StepController
from ..stepper import Effects, Simulation, Window
from . import messages as M
from .controls import Controls
from .inbox import Inbox
from .outbox import Outbox
from .segment import Segment

STATS_EVERY = 0.1         # s between stats messages
PROFILE_EVERY = 1.0       # s between tip-profile captures
FIT_EVERY = 0.25          # s between speed fits
CHUNK_TARGET = 0.008      # s of compiled work between looks at the controls
BREAKS_FLUSH = 2000       # breaks per batch at most
POINT_REFRESH = 3.0       # s between refreshed (non-final) V-G points
HOLD_POLL = 0.005         # s between looks at the controls while a run is held


def warm_up() -> None:
    """Compile (or load from the disk cache) the kernels for both live dtypes."""
    p = RunParams(L=8, W=24, a0=6, eps0=0.3)
    for dtype in (np.float32, np.float64):
        sim = Simulation(p, dtype=dtype, window=Window(2.0, 1.0))
        sim.advance(max_steps=50)
        sim.advance(max_steps=5, stop_on_tip=True)
        encode_frame(sim, Viewport(), seq=0)


def lower_thread_priority(nice: int) -> int | None:
    """Raise the calling thread's nice value to at least ``nice`` (Linux: nice is per
    thread, and the OpenMP workers a thread starts later inherit it); returns the value
    now in force, or None where a thread's priority cannot be set on its own."""
    if not sys.platform.startswith("linux") or nice <= 0:
        return None
    tid = threading.get_native_id()
    try:
        os.setpriority(os.PRIO_PROCESS, tid, max(nice, os.getpriority(os.PRIO_PROCESS, tid)))
        return os.getpriority(os.PRIO_PROCESS, tid)
    except OSError:
        return None


def idle_error(idle_s: float) -> M.Error:
    return M.Error(message=(
        f"no control message for {idle_s:g} s and nothing running: the live session is "
        "closed to free its slot (CRACKSCOPE_LIVE_IDLE_S)"))


def take_events(sim: Simulation) -> np.ndarray:
    """Break events since the last call (and forget them: a live run is endless)."""
    ev = sim.events()
    sim._events.clear()  # the Simulation keeps every event; a live session must not
    return ev


class LiveSession(Controls):
    """One live simulation, driven by control messages, feeding an Outbox."""

    def __init__(self, *, frame_rate: float = 30.0, queue_limit: int = 64,
                 default_accuracy: str = "preview", wake: Callable[[], None] = lambda: None,
                 control_limit: int = 64, idle_s: float | None = None,
                 max_s: float | None = None, memory_budget: float | None = None,
                 on_exit: Callable[[], None] = lambda: None, nice: int = 0,
                 hold_s: float = 0.0,
                 clock: Callable[[], float] = time.perf_counter):
        self.frame_rate = frame_rate
        self.nice = nice          # the simulation thread's nice value (lower priority)
        self.thread_nice: int | None = None  # as set, once the thread runs
        self.hold_s = hold_s      # a frame is due and the reader wants none: wait this long
        self.clock = clock  # seconds of wall time (a script may give its own)
        self.default_accuracy = default_accuracy
        self.outbox = Outbox(queue_limit, wake)
        self.controls = Inbox(control_limit)
        self.idle_s, self.max_s = idle_s, max_s
        self.memory_budget = memory_budget
        self._on_exit = on_exit
        self._wake = wake
        self.ended: str | None = None  # why the thread ended: closed | idle | failed
        self._last_control = self._run_since = time.monotonic()
        self.frames_sent = 0      # counted by the sender on the event loop
        self.bytes_sent = 0
        self.error: BaseException | None = None
        self._closed = threading.Event()
        self._thread = threading.Thread(target=self._main, name="crackscope-live", daemon=True)
        # what runs (simulation thread only from here on)
        self.sim: Simulation | None = None
        self.p: RunParams | None = None
        self.acc: Accuracy | None = None
        self.scene: str | None = None
        self.effects = Effects()
        self.ctl: StepController | None = None   # the step follows the crack
        self.off_line: OffLineBreaks | None = None  # breaks off the crack line near the tip
        self.stall_after = math.inf  # tip idle time after which a broken-off lattice shattered
        self.state = "idle"       # idle | running | paused | arrested | stopped
        self.vp = Viewport()
        self.lab = LabWindow()    # the lab view's still stretch, shared by every size
        self.sizes: frozenset[tuple[int, int]] = frozenset()  # viewers' size buckets
        self.speed = 1.0
        self.step_left = 0
        self.step_deadline = 0.0
        self.segment: Segment | None = None
        self.segments = 0
        self.points = 0
        self.seq = 0
        self.fps = 0.0
        self._breaks: list[list[float]] = []
        self._prev_tip = 0
        self._chunk = 16
        self._steps_rate = 0.0
        self._force_frame = False
        self._next_frame = self._last_stats = self._last_profile = 0.0
        self._last_fit = self._last_point = 0.0
        self._fps_t, self._fps_n = self.clock(), 0

    # -- event-loop side -------------------------------------------------------
    def start(self) -> None:
        self._thread.start()

    def submit(self, msg) -> bool:
        """Queue a control message; False when the client is over its queue limit."""
        self._last_control = time.monotonic()
        return self.controls.put(msg)

    def want_sizes(self, sizes) -> None:
        """Frames also for these size buckets (a shared session's viewers; any thread)."""
        self.sizes = frozenset(sizes)
        self._force_frame = True

    def close(self) -> None:
        self._closed.set()
        self.outbox.close()
        self.controls.close()  # a start queued by a client that has gone never runs

    def join(self, timeout: float | None = None) -> None:
        self._thread.join(timeout)

    @property
    def alive(self) -> bool:
        return self._thread.is_alive()

    @property
    def started(self) -> bool:
        return self._thread.ident is not None

    # -- simulation thread: the loop ------------------------------------------
    def _send(self, msg) -> None:
        self.outbox.put_must(msg.model_dump_json())

    def _main(self) -> None:
        try:
            self.thread_nice = lower_thread_priority(self.nice)  # before its first kernel
            self._loop()
            self.ended = self.ended or "closed"
        except BaseException as exc:  # report, never die silently
            self.error, self.ended = exc, "failed"
            self.outbox.put_must(M.Error(message=f"live session failed: {exc!r}")
                                 .model_dump_json(), block=False)
            raise
        finally:
            self.sim = None  # the lattice goes with the thread
            self._on_exit()  # the slot follows the thread
            self._wake()

    def _running(self) -> bool:
        return self.sim is not None and (self.state == "running" or self.step_left > 0)

    def _loop(self) -> None:
        while not self._closed.is_set():
            self._drain_controls(block=not self._running() and not self._force_frame)
            if self._closed.is_set() or self._over_time():
                return
            if self._running():
                self._work()
            now = self.clock()
            running = self._running()
            due = running and now >= self._next_frame
            if self.sim is not None and (self._force_frame or due and self.outbox.frame_wanted):
                self._frame(now)  # a still run sends a frame only when asked (a control)
            elif due and self.hold_s > 0:
                self._hold()  # its page is behind: computing on would not be seen
            if self.sim is not None and now - self._last_stats >= STATS_EVERY:
                self._stats(now)

    def _drain_controls(self, block: bool) -> None:
        first = True
        while not self._closed.is_set():
            msg = self.controls.get(timeout=0.25 if block and first else None)
            first = False
            if msg is None:
                return
            self._handle(msg)

    def _hold(self) -> None:
        """Wait, at most ``hold_s``, until the reader wants a frame; a control message
        ends the wait (and is handled)."""
        end = time.monotonic() + self.hold_s
        while not self._closed.is_set():
            left = end - time.monotonic()
            if left <= 0 or self.outbox.wait_wanted(min(left, HOLD_POLL)):
                return
            msg = self.controls.get(timeout=None)
            if msg is not None:
                self._handle(msg)
                return

    def _over_time(self) -> bool:
        """Idle too long (ends the session), or running too long (pauses it)."""
        now = time.monotonic()
        if not self._running():
            self._run_since = now
            if self.idle_s is not None and now - self._last_control > self.idle_s:
                self.ended = "idle"
                self._send(idle_error(self.idle_s))
                return True
        elif self.max_s is not None and now - self._run_since > self.max_s:
            self.state, self.step_left = "paused", 0
            self._force_frame = True
            self._send(M.Error(message=(
                f"this live run reached its maximum of {self.max_s:g} s and is paused; "
                "resume to run again (CRACKSCOPE_LIVE_MAX_S)")))
        return False

    # -- work ---------------------------------------------------------------------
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
        self._stop("arrested", "arrested", (
            f"at t/τ = {self._over_tau(self.sim.t)} the tip had not moved for t/τ = "
            f"{self._over_tau(idle)} (since t/τ = {self._over_tau(since)}; τ = η/E), "
            f"{'' if ARREST_RELAXATION_TIMES == 1 else f'{ARREST_RELAXATION_TIMES:g} × '}"
            f"the strip's relaxation time: the crack arrested "
            f"at G/G0 = {self.p.G_over_G0:.4g} (lower bound 2.4 d/L = "
            f"{self.p.lower_bound_G_over_G0():.4g})"), idle)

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
        """A time in units of τ = η/E, as the page shows t (five significant digits)."""
        return f"{t * self.p.E / self.p.eta:.5g}"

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

    def _profile(self) -> None:
        fit, p = self.segment.fit, self.p
        V = fit.V if math.isfinite(fit.V) and fit.V > 0 else None
        got = live_profile(self.sim, V, t_stop=self._stop_due(), clock=self.clock)
        self._events()
        if got is None:
            return
        x, before, after = got
        self.outbox.put_latest("profile", M.Profile(
            t=self.sim.t, x=x.astype(float).tolist(), before=before.tolist(),
            after=after.tolist(), G_over_G0=p.G_over_G0,
            V_over_V0=(V / p.V0) if V else None).model_dump_json())

    # -- output --------------------------------------------------------------------------
    def _frame(self, now: float) -> None:
        self.seq += 1
        flags = {"paused": FLAG_PAUSED, "arrested": FLAG_ARRESTED}.get(self.state, 0)
        self.outbox.put_frame(*encode_frames(self.sim, self.vp, self.sizes, seq=self.seq,
                                             flags=flags, lab=self.lab))
        period = 1.0 / self.frame_rate  # on a clock: a late frame does not delay the next
        late = now - self._next_frame
        self._next_frame = (self._next_frame if 0 <= late < period else now) + period
        self._force_frame = False

    def _stats(self, now: float) -> None:
        self._last_stats = now
        self._flush_breaks()
        seg = self.segment
        if now - self._last_fit > FIT_EVERY and self.state in ("running", "paused"):
            self._last_fit = now
            was = seg.steady
            seg.refit()
            if seg.steady and (not was or not seg.point_sent
                               or now - self._last_point > POINT_REFRESH):
                self._last_point = now
                self._point(final=False)
        if now - self._fps_t >= 1.0:
            self.fps = (self.frames_sent - self._fps_n) / (now - self._fps_t)
            self._fps_t, self._fps_n = now, self.frames_sent
        sim, p, fit = self.sim, self.p, seg.fit
        V = 0.0 if self.state == "arrested" else (fit.V if math.isfinite(fit.V) else None)
        s, h = sim.breaks
        self.outbox.put_latest("stats", M.Stats(
            t=sim.t, x_tip=sim.x_tip, V=V,
            V_err=fit.V_err if V and math.isfinite(fit.V_err) else None,
            V_over_V0=V / p.V0 if V is not None else None, G_over_G0=p.G_over_G0,
            eps0=p.eps0, breaks_stretch=s, breaks_shear=h, steady=seg.steady,
            state=self.state, segment=seg.number, fps=self.fps,
            steps_per_s=self._steps_rate).model_dump_json())
