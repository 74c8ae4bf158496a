"""How a live session shares the machine: its simulation thread (and the OpenMP workers it
starts) runs at a lower priority, and it makes a frame only when its reader wants one."""

from __future__ import annotations

import os
import sys
import threading
import time

import numba
import pytest

from crackscope.live import LiveSession
from crackscope.live.messages import CLIENT_MESSAGE
from crackscope.live.session import lower_thread_priority

pytestmark = pytest.mark.timeout(90)

SMALL = {"L": 20, "W": 120, "a0": 30, "eps0": 0.2}
#: the paper's strip at the live window: enough beads for the parallel kernels
PARALLEL = {"L": 200, "eps0": 0.2}
linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="per-thread nice is Linux's")


def send(session, **msg):
    session.submit(CLIENT_MESSAGE.validate_python(msg))


def thread_nice() -> dict[int, int]:
    """nice value of each thread of this process, by native id (/proc/self/task/*/stat)."""
    out = {}
    for tid in os.listdir("/proc/self/task"):
        with open(f"/proc/self/task/{tid}/stat") as f:
            out[int(tid)] = int(f.read().rsplit(")", 1)[1].split()[16])
    return out


def wait_for(cond, limit=30.0):
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > limit:
            raise AssertionError("timed out")
        time.sleep(0.01)


@linux
def test_the_simulation_thread_and_its_workers_run_at_the_lower_priority():
    before = thread_nice()
    session = LiveSession(nice=7)
    session.start()
    try:
        send(session, type="start", params=PARALLEL, viewport={"width": 400, "height": 200})
        wait_for(lambda: session.sim is not None and session.sim.t > 0)
        assert session.thread_nice == 7
        now = thread_nice()
        assert now[session._thread.native_id] == 7
        niced = {tid for tid, n in now.items() if n == 7}
        # its OpenMP workers are started by the calling thread, and inherit its nice value
        if session.sim.threads > 1 and numba.threading_layer() == "omp":
            assert len(niced) >= session.sim.threads, now
        # the rest of the process keeps its priority
        assert now[threading.main_thread().native_id] == before[threading.main_thread().native_id]
        assert all(now[t] == n for t, n in before.items() if t in now)
    finally:
        session.close()
        session.join(5)
    assert session.error is None


@linux
def test_priority_is_only_ever_lowered():
    got = []

    def body():
        got.append(lower_thread_priority(5))
        got.append(lower_thread_priority(3))  # never raised back (nor could it be)
        got.append(lower_thread_priority(0))

    t = threading.Thread(target=body)
    t.start()
    t.join()
    assert got == [5, 5, None]
    assert lower_thread_priority(0) is None  # 0: nothing done (this thread keeps its own)


def frames(session) -> list[bytes]:
    return [p for kind, p in session.outbox.take() if kind == "bytes"]


def test_no_frame_is_made_while_the_reader_wants_none_but_the_run_goes_on():
    session = LiveSession(frame_rate=60)
    session.start()
    try:
        send(session, type="start", params=SMALL, viewport={"width": 200, "height": 40})
        wait_for(lambda: session.outbox.frames_put > 3)
        session.outbox.frame_wanted = False
        time.sleep(0.1)  # a frame being made as it was set may still come
        frames(session)
        put0, t0 = session.outbox.frames_put, session.sim.t
        time.sleep(0.6)
        assert frames(session) == [] and session.outbox.frames_put == put0
        assert session.sim.t > t0  # the simulation itself is not held
        send(session, type="set_eps0", eps0=0.21)  # a control's frame is made at once
        wait_for(lambda: session.outbox.frames_put == put0 + 1, 5)
        time.sleep(0.3)
        assert session.outbox.frames_put == put0 + 1
        session.outbox.frame_wanted = True  # the reader can send again: frames on the clock
        t1 = time.monotonic()
        wait_for(lambda: session.outbox.frames_put >= put0 + 10, 5)
        assert time.monotonic() - t1 < 2.0
    finally:
        session.close()
        session.join(5)
    assert session.error is None


def test_a_held_run_waits_for_its_reader_and_a_control_ends_the_wait():
    """With ``hold_s`` a run whose reader wants no frame stops computing (for at most
    ``hold_s`` at a time): about one frame period of work per frame taken."""
    session = LiveSession(frame_rate=60, hold_s=1.0)
    session.start()
    try:
        send(session, type="start", params=SMALL, viewport={"width": 200, "height": 40})
        wait_for(lambda: session.outbox.frames_put > 3)
        session.outbox.frame_wanted = False
        time.sleep(0.2)
        t0 = session.sim.t
        time.sleep(0.3)  # within one hold: the simulated time stands still
        assert session.sim.t == t0
        t1 = time.monotonic()  # a control is handled at once, and its frame made
        send(session, type="set_eps0", eps0=0.21)
        wait_for(lambda: session.sim.p.eps0 == 0.21, 2)
        assert time.monotonic() - t1 < 0.2
        time.sleep(2.2)  # each hold ends after hold_s: the run goes on, slowly
        assert session.sim.t > t0
        session.outbox.frame_wanted = True  # frames again, and the run at full pace
        put = session.outbox.frames_put
        wait_for(lambda: session.outbox.frames_put >= put + 10, 5)
    finally:
        session.close()
        session.join(5)
    assert session.error is None
