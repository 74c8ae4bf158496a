"""The arrest rule (``trackers.arrest_time``), in simulated time: below the lower bound,
where no steady crack exists, a crack moved there is arrested within a few bonds' time
at the slowest speed the model allows (long before the strip's relaxation time); just
above it a slow steady crack, which breaks a bond every d/V, is never called arrested,
in a batch run or in a live session moved there."""

from __future__ import annotations

import math

import pytest

from crackscope.live.scripted import ScriptedSession
from crackscope.params import RunParams
from crackscope.run import run_point
from crackscope.starts import steady_speed
from crackscope.steady import limits
from crackscope.trackers import ARREST_BELOW_BOUND_BONDS, ARREST_STEADY_BREAKS, V_MIN_D_OVER_L

pytestmark = pytest.mark.timeout(300)


def eps0_at(L: float, of_bound: float) -> float:
    """eps0 whose G is ``of_bound`` times the lower bound at L/d = L (d = 1)."""
    lower = limits(RunParams(L=L, W=8 * L, a0=2 * L))["V_to_0"]["G_over_G0"]
    return RunParams().eps_c * math.sqrt(of_bound * lower)


def moved_to(L: float, running: float, then: float, run_for: float) -> tuple[ScriptedSession, float]:
    """A live crack run at ``running`` x the bound over 2 L of path, then moved to
    ``then`` x the bound and run for ``run_for`` relaxation times (or until it stops)."""
    run = ScriptedSession()
    run.control(type="start", params={"L": L, "W": 8 * L, "a0": 2 * L,
                                      "eps0": eps0_at(L, running)}, accuracy="quick")
    sim = run.session.sim
    x0 = sim.x_tip
    run.run_until(lambda: sim.x_tip > x0 + 2 * L)
    assert run.session.state == "running"
    run.control(type="set_eps0", eps0=eps0_at(L, then))
    t_change = sim.t
    run.run_until(lambda: sim.t > t_change + run_for * sim.p.relaxation_time)
    return run, t_change


def test_a_crack_moved_below_the_bound_arrests_within_a_few_bond_times():
    run, t_change = moved_to(100, running=3.0, then=0.6, run_for=1.5)
    p, sim, stops = run.session.p, run.session.sim, run.session.run.tip_stops
    bond_time = p.d / (V_MIN_D_OVER_L * p.d / p.L * p.V0)  # d/V of the slowest crack
    stop, = run.of_type("stopped")
    assert stop["reason"] == "arrested" and stops.arrest_rule == "below_bound"
    assert stop["idle"] == pytest.approx(ARREST_BELOW_BOUND_BONDS * bond_time, rel=1e-3)
    # the tip may break a few more bonds on its way to rest, each within the rule's time
    assert stop["t"] - t_change <= 2 * ARREST_BELOW_BOUND_BONDS * bond_time
    assert stop["t"] - t_change < 0.5 * p.relaxation_time  # the old rule: 1 relaxation time
    assert run.of_type("point")[-1]["arrested"]


@pytest.mark.parametrize("L, of_bound", [(11, 1.1), (20, 1.1), (100, 1.23)])
def test_a_slow_steady_crack_just_above_the_bound_is_not_arrested(L, of_bound):
    """Just above the bound: the batch run (the steady start) becomes steady, and a
    live crack moved there from 3 G_lb runs on for 3 relaxation times (many times the
    rule's ARREST_STEADY_BREAKS intervals d/V), though the field scaled down by the
    move first rebuilds its concentration (at L/d = 100 for about 10 d/V)."""
    p = RunParams(L=L, W=8 * L, a0=2 * L, eps0=eps0_at(L, of_bound))
    _, V = steady_speed(p)
    batch = run_point(p, "quick")
    assert batch.stop_reason == "steady", batch.message
    assert batch.V == pytest.approx(V, rel=0.1)
    run, t_change = moved_to(L, running=3.0, then=of_bound, run_for=3.0)
    sim, stops = run.session.sim, run.session.run.tip_stops
    assert not run.of_type("stopped") and run.session.state == "running"
    assert stops.arrest_rule == "steady_breaks"
    assert stops.arrest_after == pytest.approx(ARREST_STEADY_BREAKS * p.d / V)
    assert sim.t - t_change > 4 * stops.arrest_after  # it ran on past the rule, many times
