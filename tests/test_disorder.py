"""Threshold disorder: eps_c (1 + w U) per bond, U uniform in [-1, 1], seeded."""

import numpy as np
import pytest

from crackscope import kernels as K
from crackscope.params import RunParams
from crackscope.run import run_point
from crackscope.stepper import Effects, Simulation, Window

P = RunParams(L=10, W=100, a0=20, eps0=0.2)

#: a run that propagated: to the far edge, or to a settled speed fit
RAN = {"completed", "steady"}


def run(effects, p=P, steps=20_000, **kw):
    sim = Simulation(p, effects=effects, **kw)
    sim.advance(max_steps=steps)
    return sim


def test_fixed_seed_reproduces_exactly():
    eff = Effects(disorder_width=0.2, disorder_seed=7)
    a, b = run(eff), run(eff)
    assert len(a.events()) > 20
    np.testing.assert_array_equal(a.events(), b.events())
    np.testing.assert_array_equal(a.state.u, b.state.u)
    c = run(Effects(disorder_width=0.2, disorder_seed=8))
    assert not np.array_equal(a.events()[:, K.EV_T], c.events()[:, K.EV_T][:len(a.events())])


def test_fixed_seed_reproduces_in_a_moving_window():
    """New columns draw their thresholds as the window moves: still reproducible."""
    p = RunParams(L=10, W=400, a0=20, eps0=0.2)
    eff = Effects(disorder_width=0.1, disorder_seed=3)
    a, b = (run(eff, p, 4_000, window=Window()) for _ in range(2))
    assert a.state.col_offset > 0
    np.testing.assert_array_equal(a.events(), b.events())


def test_zero_width_is_the_plain_engine():
    plain = run(Effects())
    zero = run(Effects(disorder_width=0.0, disorder_seed=99))
    np.testing.assert_array_equal(plain.events(), zero.events())
    np.testing.assert_array_equal(plain.state.u, zero.state.u)


def test_disorder_path_with_uniform_thresholds_is_the_plain_engine():
    """The kernels' per-bond-threshold branch, fed every threshold equal to
    eps_c d, runs bit for bit as the plain engine."""
    plain = run(Effects())
    sim = Simulation(P, effects=Effects(disorder_width=0.3, disorder_seed=1))
    sim.state.ths[:] = sim.threshold
    sim.state.thh[:] = sim.threshold
    sim.advance(max_steps=20_000)
    np.testing.assert_array_equal(plain.events(), sim.events())
    np.testing.assert_array_equal(plain.state.u, sim.state.u)


def test_thresholds_within_width():
    sim = Simulation(P, effects=Effects(disorder_width=0.25, disorder_seed=2))
    for th in (sim.state.ths, sim.state.thh):
        assert th.shape == sim.state.ws.shape
        assert np.all(th >= 0.75 * sim.threshold) and np.all(th <= 1.25 * sim.threshold)
        assert th.std() > 0.1 * sim.threshold


def test_bonds_below_the_load_break_at_t0():
    """Thresholds below eps0 d break at once, at t = 0 (not before)."""
    sim = Simulation(P, effects=Effects(disorder_width=0.6, disorder_seed=5))
    assert (sim.state.ths[1:-1, :-1] < P.eps0 * P.d).any()
    sim.advance(max_steps=200)
    ev = sim.events()
    assert len(ev) and np.all(ev[:, K.EV_T] >= 0) and ev[0, K.EV_T] == 0.0
    assert np.all(np.diff(ev[:, K.EV_T]) >= 0)
    assert np.all(np.isfinite(sim.state.u))


def test_disordered_run_point_is_sound():
    r = run_point(P, "standard", full_strip=True,
                  effects=Effects(disorder_width=0.1, disorder_seed=4))
    assert r.stop_reason in RAN and np.isfinite(r.V) and r.V > 0
    plain = run_point(P, "standard", full_strip=True)
    assert r.V == pytest.approx(plain.V, rel=0.5)


@pytest.mark.parametrize("width", [-0.1, 1.0, 1.5])
def test_invalid_width_rejected(width):
    with pytest.raises(ValueError):
        Effects(disorder_width=width)
