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
an edge.  The session is the thread and its loop; it composes a ``ControlHandler``
(``controls.py``: a table from message type to handler, and the run it builds), the
``LiveRun`` that handler holds (``work.py``: the lattice, its trackers and stops) and a
``LiveOutput`` (``output.py``: the view, frames, stats, profiles), each with its own state.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from typing import Callable

import numpy as np

from ..accuracy import get_accuracy
from ..observers.frames import Viewport, encode_frame
from ..params import DEFAULT_MAX_BEADS, RunParams
from ..stepper import Simulation, Window
from . import messages as M
from .controls import ControlHandler
from .inbox import Inbox
from .outbox import Outbox
from .output import STATS_EVERY, LiveOutput
from .segment import Segment
from .work import LiveRun

HOLD_POLL = 0.005         # s between looks at the controls while a run is held


#: set while warm_up() compiles or loads the kernels: a session started meanwhile waits
#: for them where a closed page can still end it, instead of inside numba's compile lock
WARMING = threading.Event()


def warm_up(first: str = "preview") -> None:
    """Compile (or load from the disk cache) the kernels for both live dtypes: first those of
    the accuracy ``first`` (the live default's), after which live runs start, then the
    other dtype's (a run of that dtype meanwhile waits for them in numba's compiler lock)."""
    dtypes = [np.dtype(get_accuracy(first).np_dtype)]
    dtypes += [d for d in (np.dtype(np.float32), np.dtype(np.float64)) if d != dtypes[0]]
    WARMING.set()
    try:
        _warm(dtypes[0])
    finally:
        WARMING.clear()
    _warm(dtypes[1])


def _warm(dtype) -> None:
    sim = Simulation(RunParams(L=8, W=24, a0=6, eps0=0.3), dtype=dtype, window=Window(2.0, 1.0))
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


class LiveSession:
    """One live simulation, driven by control messages, feeding an Outbox."""

    def __init__(self, *, frame_rate: float = 30.0, queue_limit: int = 64,
                 default_accuracy: str = "preview", wake: Callable[[], None] = lambda: None,
                 control_limit: int = 64, idle_s: float | None = None,
                 max_s: float | None = None, memory_budget: float | None = None,
                 on_exit: Callable[[], None] = lambda: None, nice: int = 0,
                 hold_s: float = 0.0, pick_threads: bool = True,
                 max_beads: int = DEFAULT_MAX_BEADS,
                 clock: Callable[[], float] = time.perf_counter):
        self.nice = nice          # the simulation thread's nice value (lower priority)
        self.thread_nice: int | None = None  # as set, once the thread runs
        self.hold_s = hold_s      # a frame is due and the reader wants none: wait this long
        self.clock = clock  # seconds of wall time (a script may give its own)
        self.outbox = Outbox(queue_limit, wake)
        self.controls = Inbox(control_limit)
        self.out = LiveOutput(self.outbox, frame_rate=frame_rate, clock=clock)
        self.handler = ControlHandler(self.out, default_accuracy=default_accuracy, clock=clock,
                                      memory_budget=memory_budget, pick_threads=pick_threads,
                                      max_beads=max_beads)
        self.idle_s, self.max_s = idle_s, max_s
        self._on_exit = on_exit
        self._wake = wake
        self.kept: Callable[[], bool] = lambda: False  # true: never idles out (a shared run)
        self.ended: str | None = None  # why the thread ended: closed | idle | failed
        self._last_control = self._run_since = time.monotonic()
        self.bytes_sent = 0       # counted by the sender on the event loop
        self.error: BaseException | None = None
        self._closed = threading.Event()
        self._thread = threading.Thread(target=self._main, name="crackscope-live", daemon=True)

    # -- what runs, for reading ------------------------------------------------
    @property
    def run(self) -> LiveRun | None:
        return self.handler.run

    @property
    def sim(self) -> Simulation | None:
        return None if self.run is None else self.run.sim

    @property
    def p(self) -> RunParams | None:
        return None if self.run is None else self.run.sim.p

    @property
    def state(self) -> str:
        return self.handler.state

    @property
    def segment(self) -> Segment | None:
        return None if self.run is None else self.run.segment

    @property
    def segments(self) -> int:
        return 0 if self.run is None else self.run.segments

    @property
    def frames_sent(self) -> int:
        return self.out.frames_sent

    @frames_sent.setter
    def frames_sent(self, n: int) -> None:
        self.out.frames_sent = n

    # -- event-loop side -------------------------------------------------------
    def start(self) -> None:
        self._thread.start()

    def submit(self, msg) -> bool:
        """Queue a control message; False when the client is over its queue limit."""
        self._last_control = time.monotonic()
        return self.controls.put(msg)

    def want_sizes(self, sizes) -> None:
        """Frames also for these size buckets (a shared session's viewers; any thread)."""
        self.out.sizes = frozenset(sizes)
        self.out.force_frame = True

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
            self.handler.run = None  # the lattice goes with the thread
            self._on_exit()  # the slot follows the thread
            self._wake()

    def _running(self) -> bool:
        return self.run is not None and self.run.running

    def _loop(self) -> None:
        out = self.out
        while not self._closed.is_set():
            self._drain_controls(block=not self._running() and not out.force_frame)
            if self._closed.is_set() or self._over_time():
                return
            if self._running():
                self.run.work(self.wait_for_control)
            now = self.clock()
            due = self._running() and out.frame_due(now)
            if self.run is not None and (out.force_frame or due and self.outbox.frame_wanted):
                out.frame(self.run, now)  # a still run sends a frame only when asked (a control)
            elif due and self.hold_s > 0:
                self._hold()  # its page is behind: computing on would not be seen
            if self.run is not None and now - out.last_stats >= STATS_EVERY:
                out.stats(self.run, now)

    def _drain_controls(self, block: bool) -> None:
        first = True
        while not self._closed.is_set():
            msg = self.controls.get(timeout=0.25 if block and first else None)
            first = False
            if msg is None:
                return
            self.handler.handle(msg)

    def wait_for_control(self, pause: float) -> None:
        """Sleep ``pause`` seconds (at most 0.5), but wake for a control message."""
        msg = self.controls.get(timeout=min(pause, 0.5))
        if msg is not None:
            self.handler.handle(msg)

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
                self.handler.handle(msg)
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
                self.out.send(idle_error(self.idle_s))
                return True
        elif self.max_s is not None and now - self._run_since > self.max_s:
            self.run.state, self.run.step_left = "paused", 0
            self.out.force_frame = True
            self.out.send(M.Error(message=(
                f"this live run reached its maximum of {self.max_s:g} s and is paused; "
                "resume to run again (CRACKSCOPE_LIVE_MAX_S)")))
        return False
