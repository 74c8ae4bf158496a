"""The step follows the crack: V is never set by dt, and every run ends.

Forward Euler passes a break's effect to the next bond one step later, so a
fixed step caps the tip at about one site per step (V = d/dt).  The presets
bound the tip advance per step instead, and their V agrees with the exact
steady solver within each preset's stated bound up to the upper end."""

import functools
import json
import math

import pytest

from crackscope import kernels as K
from crackscope.accuracy import PRESETS
from crackscope.cli import main
from crackscope.params import RunParams
from crackscope.run import run_point
from crackscope.steady import steady_for_G
from crackscope.stepcontrol import StepController, prior_speed
from crackscope.stepper import Simulation


def strip(ratio: float, L: float = 11) -> RunParams:
    """eps0 = ratio * eps_c on the strip of the hang: 300 x 12 beads at L = 11."""
    return RunParams(L=L, W=300, a0=50, eps0=0.35 * ratio)


@functools.cache
def steady_V(ratio: float, L: float = 11) -> float:
    return steady_for_G(strip(ratio, L), ratio**2).V


@pytest.mark.parametrize("ratio", [0.9, 0.97, 0.99])
@pytest.mark.parametrize("preset", list(PRESETS))
@pytest.mark.parametrize("start", ["homogeneous", "steady"])
def test_presets_meet_their_bound_against_the_steady_solver(preset, ratio, start):
    """The paper's start owes nothing to the steady solver, so its agreement is the
    independent check; the steady start (every preset's default) must hold the same."""
    acc = PRESETS[preset]
    r = run_point(strip(ratio), acc, start=start)
    assert r.stop_reason == "steady" and not r.step_limited
    assert abs(r.V / steady_V(ratio) - 1) <= acc.V_bound
    assert r.sites_per_step <= acc.sites_per_step
    # the reported uncertainty covers the error, and the error bar is no smaller than it
    assert abs(r.V - steady_V(ratio)) <= 3 * r.V_err


@pytest.mark.parametrize("preset", list(PRESETS))
def test_near_eps_c_the_speed_is_the_crack_s_not_the_step_s(preset):
    """eps0 = 0.9995 eps_c: a fixed step ran at exactly V = d/dt and called it steady."""
    acc = PRESETS[preset]
    r = run_point(strip(0.9995), acc)
    assert r.stop_reason == "steady" and math.isfinite(r.V)
    assert r.sites_per_step <= acc.sites_per_step and not r.step_limited
    assert abs(r.V / steady_V(0.9995) - 1) <= acc.V_bound


def test_a_fixed_step_near_eps_c_is_flagged_with_its_bound():
    fixed = PRESETS["standard"].with_(extrapolate=False, sites_per_step=None)
    r = run_point(strip(0.9995), fixed)
    assert r.V * r.dt / r.params["d"] == pytest.approx(1.0, rel=0.05)  # one site per step
    assert r.step_limited and r.step_bound >= 0.4
    assert r.V_err >= 0.4 * r.V  # never a tiny error bar at V = d/dt


def test_the_cli_warns_of_a_step_limited_speed(capsys):
    argv = ["run", "--json", "--eps0", str(0.35 * 0.9995), "--L", "11", "--W", "300",
            "--a0", "50", "--accuracy", "preview", "--fixed-step"]
    assert main(argv) == 0
    out = capsys.readouterr()
    r = json.loads(out.out)
    assert r["step_limited"] is True and r["step_bound"] == "inf"  # the step sets V: no bound
    assert "limited by the time step" in out.err and len(out.err.strip().splitlines()) == 1


def test_the_hang_at_099_eps_c_ends():
    """`crackscope run --eps0 0.3465 --L 11 --W 300 --a0 50 --accuracy standard` ran
    for ever: the pair's coarse run moved 0.95 sites per step, its block speeds beat
    between 8.6 and 9.9 and never became steady, and a windowed run had no other end
    (each fit, over the whole growing history, made it slower still)."""
    r = run_point(strip(0.99), "standard")
    assert r.stop_reason == "steady"
    assert abs(r.V / steady_V(0.99) - 1) <= PRESETS["standard"].V_bound
    old_coarse = PRESETS["standard"].with_(extrapolate=False, sites_per_step=None)
    r = run_point(strip(0.99), old_coarse)
    assert r.stop_reason in ("steady", "limit") and r.step_limited
    if r.stop_reason == "limit":
        assert "no steady state" in r.message


def test_the_controller_keeps_the_tip_below_its_sites_per_step():
    p = strip(0.99)
    sim = Simulation(p, dt_frac=0.5, window=PRESETS["standard"].window)
    ctl = StepController(sim, 0.1, dt_frac=0.5)  # no prior: starts at the ceiling
    assert sim.dt == pytest.approx(0.5 * p.euler_dt_max)
    while sim.tip_count < p.crack_cols + 120:
        sim.advance(max_steps=5000, tip_stop=sim.tip_count + 4)
        ctl.look()
    assert ctl.changes >= 1 and ctl.rung >= 3
    t0, x0 = sim.t, sim.tip_count
    sim.advance(max_steps=1 << 40, tip_stop=x0 + 40)
    V = (sim.tip_count - x0) * p.d / (sim.t - t0)
    assert V * sim.dt / p.d <= 0.1
    assert V == pytest.approx(steady_V(0.99), rel=0.1)


def test_the_prior_is_near_the_steady_speed():
    for ratio in (0.97, 0.99, 0.9995):
        assert prior_speed(strip(ratio)) == pytest.approx(steady_V(ratio), rel=0.02)
    assert prior_speed(strip(0.9)) == pytest.approx(steady_V(0.9), rel=0.1)


def test_a_change_of_step_keeps_the_last_substep_s_true_length():
    p = strip(0.9)
    sim = Simulation(p, dt_frac=0.5)
    sim.advance(max_steps=1 << 30, stop_on_tip=True)
    length = sim.state.fst[K.HPREV] * sim.dt
    sim.set_step(sim.hc / 4)
    assert sim.state.fst[K.HPREV] * sim.dt == pytest.approx(length, rel=1e-14)
    t = sim.t
    sim.advance(max_steps=1 << 30, stop_on_tip=True)
    ev = sim.events()
    assert ev[-1, K.EV_T] > t and (ev[:, K.EV_T][1:] >= ev[:, K.EV_T][:-1]).all()
    with pytest.raises(ValueError):
        sim.set_step(0.3)  # beyond the stable step 1/4


def test_a_fast_tip_shape_is_captured_at_the_crack_s_speed():
    """Fig. 2's fast tip (near eps_c) is taken from a crack whose step follows it."""
    from crackscope.observers.shape import tip_shape_run

    s = tip_shape_run(strip(0.99), PRESETS["standard"], advance=60, span=6)
    assert s.V_local == pytest.approx(steady_V(0.99), rel=0.05)  # a fixed step: 9.5
