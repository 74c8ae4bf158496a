"""The live jump at the paper's size: a crack running at eps0 = 0.2 on the paper's strip
(L = 200) moved to 0.345 (0.986 eps_c) reports the fresh start's speed, within the
preset's bound, or a shattering that says what broke and where; never an arrest with
V = 0, never a session that sits "running" with a frozen tip (docs/physics.md).

A real server on a loopback port and a real WebSocket client.  Where in its break cycle
the tip is at the jump decides which of the two it is (the wall clock's choice), so the
jump is made at three tip positions."""

from __future__ import annotations

import json
import time

import pytest
from websockets.sync.client import connect

from crackscope.accuracy import PRESETS
from crackscope.api.schemas import SERVER_MESSAGE
from crackscope.api.settings import Settings
from crackscope.api.testing import running_server

pytestmark = [pytest.mark.slow, pytest.mark.timeout(900)]

NEAR = 0.345
JUMP_AT = (420, 480, 540)  # x_tip of the crack at 0.2 when eps0 jumps
RESULT_WITHIN = 180.0      # s of wall time for a point or a stop after the jump


@pytest.fixture(scope="module")
def url():
    with running_server(Settings(max_live=2, warmup=True, live_idle_s=600)) as (base, _):
        yield base.replace("http", "ws") + "/ws/live"


def read_until(ws, until, limit):
    """Server messages until one satisfies ``until``; fails on a silent session."""
    t0, last, got = time.monotonic(), None, []
    while time.monotonic() - t0 < limit:
        m = ws.recv(timeout=limit)
        if isinstance(m, bytes):
            continue
        msg = json.loads(m)
        SERVER_MESSAGE.validate_python(msg)
        got.append(msg)
        if msg["type"] == "stats":
            last = msg
        if until(msg):
            return got
    raise AssertionError(f"nothing within {limit} s; last stats {last}")


def started(ws, eps0, accuracy):
    ws.recv(timeout=30)  # hello
    ws.send(json.dumps({"type": "start", "params": {"eps0": eps0}, "accuracy": accuracy,
                        "viewport": {"width": 200, "height": 40, "mode": "window"}}))


def ended(segment):
    return lambda m: (m["type"] == "point" and m["segment"] == segment) or m["type"] == "stopped"


@pytest.mark.parametrize("accuracy", ["preview", "standard"])
def test_a_jump_near_eps_c_at_the_paper_size_runs_or_shatters(url, accuracy):
    bound = PRESETS[accuracy].V_bound
    with connect(url, max_size=None) as ws:
        started(ws, NEAR, accuracy)
        fresh = read_until(ws, ended(1), RESULT_WITHIN)[-1]
    assert fresh["type"] == "point" and fresh["V"] > 0 and not fresh["step_limited"]
    outcomes = []
    for x_jump in JUMP_AT:
        with connect(url, max_size=None) as ws:
            started(ws, 0.2, accuracy)
            read_until(ws, lambda m: m["type"] == "stats" and m["x_tip"] >= x_jump, 120)
            ws.send(json.dumps({"type": "set_eps0", "eps0": NEAR}))
            after = read_until(ws, ended(2), RESULT_WITHIN)
        for m in after:
            assert not (m["type"] == "point" and (m["arrested"] or m["V"] == 0)), m
        last = after[-1]
        if last["type"] == "stopped":
            assert last["reason"] == "shattered", last
            assert "broke off the crack line" in last["message"] and "rows" in last["message"]
            outcomes.append(("shattered", last["message"]))
        else:
            assert not last["step_limited"]
            assert abs(last["V"] - fresh["V"]) <= bound * fresh["V"], (last, fresh)
            ligaments = [m for m in after if m["type"] == "ligament"]
            outcomes.append(("ran", last["V"], [m["message"] for m in ligaments]))
    print(f"{accuracy}: fresh start V = {fresh['V']:.5g}; jumps at x_tip {JUMP_AT}: {outcomes}")
