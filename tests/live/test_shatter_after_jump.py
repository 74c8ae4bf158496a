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

The session is scripted (``live/scripted.py``) so the moves are made at set
simulated times and each case repeats exactly; ``benchmarks/live_jumps.py``
prints the wider table."""

from __future__ import annotations

import pytest

from crackscope.accuracy import PRESETS
from crackscope.live.scripted import ScriptedSession
from crackscope.params import RunParams
from crackscope.steady import steady_for_G
from crackscope.stepcontrol import prior_speed
from crackscope.steperror import stall_time

pytestmark = pytest.mark.timeout(300)

SLOW, MIDDLE, NEAR = 0.08, 0.33, 0.345
HOLD = 10.0            # time units between the two moves
RESULT_WITHIN = 300.0  # time units after the second move


def two_moves(first_move_at: float, hold: float = HOLD) -> ScriptedSession:
    run = ScriptedSession()
    run.control(type="start", params={"eps0": SLOW}, accuracy="preview")
    sim = run.session.sim
    run.run_until(lambda: sim.t >= first_move_at)
    assert run.session.state == "running" and sim.x_tip > 400
    run.control(type="set_eps0", eps0=MIDDLE)
    t_hold = sim.t + hold
    run.run_until(lambda: sim.t >= t_hold)
    if run.session.state == "running":
        run.control(type="set_eps0", eps0=NEAR)
        t_jump = sim.t
        run.run_until(lambda: sim.t > t_jump + RESULT_WITHIN or any(
            m["eps0"] == NEAR for m in run.of_type("point")))
    return run


# at t = 1500 the first move shatters the lattice around the tip; at t = 1510 the crack runs on
@pytest.mark.parametrize("first_move_at", [1500.0, 1510.0])
def test_a_slow_crack_moved_to_near_eps_c_runs_or_is_told_as_shattered(first_move_at):
    run = two_moves(first_move_at)
    session, sim = run.session, run.session.sim
    stops = run.of_type("stopped")
    points = [m for m in run.of_type("point") if m["eps0"] >= MIDDLE]
    print(f"t = {sim.t:.5g}, x_tip = {sim.x_tip:g}: {stops or points[-1:]}")
    assert not any(m["arrested"] or m["V"] == 0 for m in points)
    if stops:
        assert session.state == "stopped" and [m["reason"] for m in stops] == ["shattered"]
        assert "bonds broke off the crack line" in stops[0]["message"]
        idle = sim.t - session.segment.t_last_tip
        assert idle <= 2 * stall_time(session.p, prior_speed(session.p))  # not 32,000
    else:
        assert session.state == "running", "a frozen tip is neither a point nor a stop"
        V = next(m["V"] for m in points if m["eps0"] == NEAR)
        fresh = steady_for_G(RunParams(eps0=NEAR), (NEAR / 0.35) ** 2).V
        assert abs(V / fresh - 1) <= PRESETS["preview"].V_bound, (V, fresh)
