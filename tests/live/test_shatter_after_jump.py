"""A slow crack at the paper's size taken to near eps_c in two moves of the slider
(0.08 -> 0.33, held ten time units, -> 0.345).  Where in its break cycle the tip
is at the first move decides what follows (docs/physics.md): either the crack
runs on at the new speed, or the first move's rescaled field breaks hundreds of
bonds off the crack line around the tip, the crack layer's own tip stops, and
the damage runs on ahead of it.  The second move starts a new segment, but the
damage is the lattice's, not the segment's: the session must then report
``shattered`` once the tip has been idle for the stall time
(``steperror.stall_time``, 16 time units here), not sit "running" with a frozen
tip for the strip's relaxation time (32,000 time units) as it used to.

The session is driven as its own thread drives it (``_handle`` a control,
``_work`` a chunk, ``_stats`` between), in the test's thread, so the moves are
made at set simulated times; its clock gives every chunk exactly the session's
target time, so the chunks (and with them the step controller's looks) are the
same on every machine and each case repeats exactly."""

from __future__ import annotations

import json
import time
from types import SimpleNamespace

import pytest

from crackscope.accuracy import PRESETS
from crackscope.live import LiveSession, session as live_session
from crackscope.live.messages import CLIENT_MESSAGE
from crackscope.params import RunParams
from crackscope.steady import steady_for_G
from crackscope.stepcontrol import prior_speed
from crackscope.steperror import stall_time

pytestmark = pytest.mark.timeout(300)

SLOW, MIDDLE, NEAR = 0.08, 0.33, 0.345
HOLD = 10.0            # time units between the two moves
RESULT_WITHIN = 300.0  # time units after the second move
STATS_EVERY = 10       # chunks


@pytest.fixture
def chunk_clock(monkeypatch):
    """perf_counter as the session reads it: CHUNK_TARGET per reading, so every
    chunk keeps its size."""
    now = [0.0]

    def perf_counter():
        now[0] += live_session.CHUNK_TARGET
        return now[0]

    monkeypatch.setattr(live_session, "time", SimpleNamespace(
        perf_counter=perf_counter, monotonic=time.monotonic))
    return perf_counter


# at t = 1500 the first move shatters the lattice around the tip; at t = 1510 the crack runs on
@pytest.mark.parametrize("first_move_at", [1500.0, 1510.0])
def test_a_slow_crack_moved_to_near_eps_c_runs_or_is_told_as_shattered(chunk_clock,
                                                                        first_move_at):
    session = LiveSession()
    seen: list[dict] = []

    def control(**msg):
        session._handle(CLIENT_MESSAGE.validate_python(msg))

    def run_until(done):
        chunks = 0
        while not done() and session.state == "running":
            session._work()
            chunks += 1
            if chunks % STATS_EVERY == 0:
                session._stats(chunk_clock())
            seen.extend(json.loads(text) for what, text in session.outbox.take()
                        if what == "text")

    control(type="start", params={"eps0": SLOW}, accuracy="preview")
    sim = session.sim
    run_until(lambda: sim.t >= first_move_at)
    assert session.state == "running" and sim.x_tip > 400
    control(type="set_eps0", eps0=MIDDLE)
    t_hold = sim.t + HOLD
    run_until(lambda: sim.t >= t_hold)
    if session.state == "running":
        control(type="set_eps0", eps0=NEAR)
        t_jump = sim.t
        run_until(lambda: sim.t > t_jump + RESULT_WITHIN or any(
            m["type"] == "point" and m["eps0"] == NEAR for m in seen))
    stops = [m for m in seen if m["type"] == "stopped"]
    points = [m for m in seen if m["type"] == "point" and m["eps0"] >= MIDDLE]
    print(f"t = {sim.t:.5g}, x_tip = {sim.x_tip:g}: {stops or points[-1:]}")
    assert not any(m["arrested"] or m["V"] == 0 for m in points)
    if stops:
        assert session.state == "stopped" and [m["reason"] for m in stops] == ["shattered"]
        assert "bonds broke off the crack line" in stops[0]["message"]
        idle = sim.t - session.segment.t_last_tip
        assert idle <= stall_time(session.p, prior_speed(session.p)) + 2.0
    else:
        assert session.state == "running", "a frozen tip is neither a point nor a stop"
        V = next(m["V"] for m in points if m["eps0"] == NEAR)
        fresh = steady_for_G(RunParams(eps0=NEAR), (NEAR / 0.35) ** 2).V
        assert abs(V / fresh - 1) <= PRESETS["preview"].V_bound, (V, fresh)
