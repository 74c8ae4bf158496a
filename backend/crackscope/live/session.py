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
an edge.  What the thread does is in the mixins: ``Controls`` (control messages),
``Work`` (chunks, events, stops) and ``Output`` (frames, stats, profiles).
"""

from __future__ import annotations

import math
import os
import sys
import threading
import time
from typing import Callable

import numpy as np

from ..accuracy import Accuracy
from ..observers.frames import LabWindow, Viewport, encode_frame
from ..params import RunParams
from ..steperror import OffLineBreaks
from ..stepcontrol import StepController
from ..stepper import Effects, Simulation, Window
from . import messages as M
from .controls import Controls
from .inbox import Inbox
from .outbox import Outbox
from .output import STATS_EVERY, Output
from .segment import Segment
from .work import Work

HOLD_POLL = 0.005         # s between looks at the controls while a run is held


#: set while warm_up() compiles or loads the kernels: a session started meanwhile waits
#: for them where a closed page can still end it, instead of inside numba's compile lock
WARMING = threading.Event()


def warm_up() -> None:
    """Compile (or load from the disk cache) the kernels for both live dtypes."""
    WARMING.set()
    try:
        p = RunParams(L=8, W=24, a0=6, eps0=0.3)
        for dtype in (np.float32, np.float64):
            sim = Simulation(p, dtype=dtype, window=Window(2.0, 1.0))
            sim.advance(max_steps=50)
            sim.advance(max_steps=5, stop_on_tip=True)
            encode_frame(sim, Viewport(), seq=0)
    finally:
        WARMING.clear()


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


class LiveSession(Controls, Work, Output):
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
        self.kept: Callable[[], bool] = lambda: False  # true: never idles out (a shared run)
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
            while WARMING.is_set() and not self._closed.wait(0.25):
                pass  # its start is handled once the kernels are ready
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
            if self.kept():
                self._last_control = now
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
