"""The live session without a socket: its state is declared up front, controls act on it."""

from __future__ import annotations

import json
import time

import pytest

from crackscope.live import LiveSession
from crackscope.live.messages import CLIENT_MESSAGE

pytestmark = pytest.mark.timeout(60)

SMALL = {"L": 20, "W": 120, "a0": 30, "eps0": 0.2}


def texts_until(session, kind, limit=20.0):
    """Messages taken from the outbox until one of ``kind`` arrives."""
    seen, t0 = [], time.monotonic()
    while time.monotonic() - t0 < limit:
        for what, payload in session.outbox.take():
            if what == "text":
                seen.append(json.loads(payload))
                if seen[-1]["type"] == kind:
                    return seen
        time.sleep(0.01)
    raise AssertionError(f"no {kind!r}; got {[m['type'] for m in seen]}")


def send(session, **msg):
    session.submit(CLIENT_MESSAGE.validate_python(msg))


def test_session_state_is_declared_in_init_and_controls_act():
    session = LiveSession(frame_rate=60, queue_limit=16)
    declared = set(vars(session))
    session.start()
    try:
        send(session, type="start", params=SMALL)
        assert texts_until(session, "started")[-1]["params"]["L"] == 20
        texts_until(session, "stats")
        send(session, type="set_eps0", eps0=0.25)
        assert texts_until(session, "ack")[-1]["of"] == "set_eps0"
        send(session, type="pause")
        assert texts_until(session, "ack")[-1]["state"] == "paused"
        send(session, type="step", breaks=2)
        send(session, type="view", width=100, height=40, mode="window")
        send(session, type="reset")
        assert texts_until(session, "started")[-1]["params"]["eps0"] == 0.25
        send(session, type="set_eps0", eps0=0.4)  # beyond eps_c: an error, the run goes on
        assert "eps_c" in texts_until(session, "error")[-1]["message"]
        send(session, type="ping")
        assert texts_until(session, "ack")[-1]["of"] == "ping"
        assert session.segment.number == session.segments == 3  # start, set_eps0, reset
    finally:
        session.close()
        session.join(5)
    assert session.error is None and not session.alive
    assert set(vars(session)) == declared  # nothing first appears outside __init__
    assert session.sim is None  # the lattice went with the thread


def test_controls_before_start_are_refused():
    session = LiveSession()
    session.start()
    try:
        send(session, type="pause")
        assert "send 'start' first" in texts_until(session, "error")[-1]["message"]
    finally:
        session.close()
        session.join(5)
