"""Energy budget: U(0) + K(0) = U + K + D + B - W, and G V = dD/dt + dB/dt."""

import math

import numpy as np
import pytest

from crackscope.observers.energy import EnergyBudget, budget_summary, sample
from crackscope.params import RunParams
from crackscope.stepper import Effects, Simulation, Window


def run_budget(p, effects=Effects(energy=True), every=200, **kw):
    sim = Simulation(p, effects=effects, **kw)
    budget = EnergyBudget(sim)
    budget.run(every=every, max_steps=2_000_000)
    return sim, budget


def test_balance_closes_with_breaking():
    p = RunParams(L=10, W=120, a0=20, eps0=0.2)
    sim, b = run_budget(p)
    assert sim.completed and sim.breaks[0] > 90
    assert b.max_residual() < 1e-10  # exact to rounding (the issue asks for 1 %)
    a = b.arrays()
    assert np.all(np.diff(a["D"]) >= -1e-12 * a["D"][-1])  # dissipation never negative
    assert a["B"][-1] == pytest.approx(sim.breaks[0] * 0.5 * p.k * (p.eps_c * p.d) ** 2,
                                       rel=1e-9)  # crack-layer bonds break at threshold
    assert budget_summary(b)["max_residual"] < 1e-10


def test_balance_closes_with_shear_breaks_and_float32():
    p = RunParams(L=10, W=100, a0=20, eps0=0.25)
    sim, b = run_budget(p, effects=Effects(energy=True, mass=6400.0))
    assert sim.breaks[1] > 0, "this setting breaks shear bonds too"
    assert b.max_residual() < 1e-10
    sim32, b32 = run_budget(p.with_(eps0=0.2), dtype=np.float32)
    assert b32.max_residual() < 1e-4


def test_grip_work_enters_the_balance():
    p = RunParams(L=10, W=120, a0=20, eps0=0.15)
    sim = Simulation(p, effects=Effects(energy=True))
    b = EnergyBudget(sim)
    b.run(every=200, max_steps=3000)
    sim.set_eps0(0.22)
    assert sim.work_grips > 0
    b.record()
    b.run(every=200, max_steps=3000)
    sim.set_eps0(0.18)  # unloading: the grips take energy back
    b.record()
    b.run(every=200, max_steps=3000)
    assert b.max_residual() < 1e-10


def test_moving_window_exchange_enters_the_balance():
    p = RunParams(L=10, W=400, a0=20, eps0=0.2)
    sim = Simulation(p, effects=Effects(energy=True), window=Window())
    b = EnergyBudget(sim)
    b.run(every=200, max_steps=40_000, until_tip=200)
    assert sim.state.col_offset > 0 and sim.work_window > 0
    assert b.max_residual() < 1e-10


def test_energy_effect_does_not_change_the_run():
    p = RunParams(L=10, W=100, a0=20, eps0=0.2)
    runs = []
    for energy in (False, True):
        sim = Simulation(p, effects=Effects(energy=energy))
        sim.advance(max_steps=20_000)
        runs.append(sim)
    a, b = runs
    np.testing.assert_array_equal(a.events(), b.events())
    np.testing.assert_array_equal(a.state.u, b.state.u)
    assert not a.est.any(), "with the effect off nothing is accumulated"
    with pytest.raises(ValueError):
        sample(a)


def test_step_identity_on_an_intact_lattice():
    """One step from a random state: U + D is conserved exactly (no breaking)."""
    p = RunParams(L=10, W=30, a0=1, eps0=0.01)
    rng = np.random.default_rng(3)
    for mass in (0.0, 5.0):
        sim = Simulation(p, effects=Effects(energy=True, mass=mass), dt_frac=1.0)
        s = sim.state
        s.buf[:, 1:-1, 1:-1] += rng.normal(0, 0.02, s.buf[:, 1:-1, 1:-1].shape)[0]
        if mass:
            s.vbuf[:, 1:-1, 1:-1] = rng.normal(0, 0.01, s.vbuf[:, 1:-1, 1:-1].shape)[0]
        e0 = sim.mechanical_energy()
        for _ in range(5):
            sim.advance(max_steps=1)
            assert sim.mechanical_energy() + sim.dissipated + sim.broken_energy == \
                pytest.approx(e0, rel=1e-13)
        assert sim.dissipated > 0


@pytest.mark.parametrize("eps0", [0.2, 0.3])
def test_steady_release_rate_is_dissipation(eps0):
    """In steady state the crack releases G V per unit time; it goes to
    dissipation and to the broken bonds: G V = dD/dt + dB/dt.  The broken
    bonds take (G0/G)(d/L) of it (one crack-layer bond per d), so
    dD/dt = G V (1 - (G0/G) d/L)."""
    L = 20
    p = RunParams(L=L, W=10 * L, a0=2 * L, eps0=eps0)
    sim, b = run_budget(p, every=100)
    assert sim.breaks[1] == 0
    rates = b.steady_rates(p.a0 + 2 * L, p.W - 2 * L)
    assert rates.closure == pytest.approx(1.0, abs=0.01)
    assert -rates.dU_dt == pytest.approx(rates.GV, rel=0.01)
    assert rates.dissipation_share == pytest.approx(1 - p.d / p.L / p.G_over_G0, abs=0.01)
    assert rates.V > 0 and math.isfinite(rates.V)
