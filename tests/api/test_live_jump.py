"""A running live session moved to near eps_c: the fresh start's speed, or a
reported shattering; never an arrested point with V = 0 (docs/physics.md)."""

from __future__ import annotations

import json
import time

import pytest
from starlette.testclient import TestClient

from crackscope.api import create_app
from crackscope.api.schemas import SERVER_MESSAGE
from crackscope.api.settings import Settings

pytestmark = pytest.mark.timeout(120)

STRIP = {"L": 20, "W": 600, "a0": 40}
NEAR = 0.99 * 0.35
VIEW = {"width": 200, "height": 30, "mode": "window"}


@pytest.fixture(scope="module")
def client():
    with TestClient(create_app(Settings(max_live=2, warmup=True))) as c:
        yield c


def messages_until(ws, until, limit=60.0):
    got = []
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        m = ws.receive()
        if m.get("bytes") is not None:
            continue
        msg = json.loads(m["text"])
        SERVER_MESSAGE.validate_python(msg)
        got.append(msg)
        if until(msg):
            return got
    raise AssertionError(f"timed out after {[m['type'] for m in got][-20:]}")


def first_point(ws, segment):
    return lambda m: (m["type"] == "point" and m["segment"] == segment) or m["type"] == "stopped"


def run_jump(client, eps0_before):
    """(messages after the jump, the fresh start's first steady point at NEAR)."""
    with client.websocket_connect("/ws/live") as ws:
        ws.receive_json()
        ws.send_json({"type": "start", "params": {**STRIP, "eps0": NEAR}, "viewport": VIEW})
        fresh = messages_until(ws, first_point(ws, 1))[-1]
    with client.websocket_connect("/ws/live") as ws:
        ws.receive_json()
        ws.send_json({"type": "start", "params": {**STRIP, "eps0": eps0_before}, "viewport": VIEW})
        messages_until(ws, first_point(ws, 1))
        ws.send_json({"type": "set_eps0", "eps0": NEAR})
        after = messages_until(ws, first_point(ws, 2))
    return after, fresh


def never_arrested_at_zero(msgs):
    for m in msgs:
        assert not (m["type"] == "point" and (m["arrested"] or m["V"] == 0)), m
        assert not (m["type"] == "stopped" and m["reason"] == "arrested"), m


def test_a_fast_crack_moved_near_eps_c_runs_at_the_fresh_start_speed(client):
    after, fresh = run_jump(client, 0.3)
    never_arrested_at_zero(after)
    assert fresh["type"] == "point" and not fresh["step_limited"]
    point = after[-1]
    assert point["type"] == "point" and point["segment"] == 2 and not point["step_limited"]
    assert point["V"] == pytest.approx(fresh["V"], rel=0.01)


def test_a_slow_crack_moved_near_eps_c_branches_and_says_where(client):
    """From eps0 = 0.2 (r = 1.73) the rescaled near-tip field of the slow crack puts the
    bonds next to the crack line over threshold at once: the tip branches (in every
    measurement, docs/physics.md; the jump's instant in the break cycle is the wall
    clock's, so the fresh start's speed is accepted as well, an arrest never)."""
    after, fresh = run_jump(client, 0.2)
    never_arrested_at_zero(after)
    last = after[-1]
    if last["type"] == "stopped":
        assert last["reason"] == "shattered"
        assert "broke off the crack line" in last["message"] and "rows" in last["message"]
    else:
        assert last["V"] == pytest.approx(fresh["V"], rel=0.01)
    assert fresh["type"] == "point" and fresh["V"] > 0  # a fresh start at NEAR runs
