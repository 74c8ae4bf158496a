"""Hard cases: stiff, near the bounds, fine and extreme strips, random parameters.

Small lattices throughout; the long variants are marked slow
(``pytest -m slow tests/test_hard_cases.py``).
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from crackscope import kernels as K
from crackscope.params import RunParams
from crackscope.run import run_point
from crackscope.stepper import Simulation

FINITE_REASONS = {"completed", "steady", "arrested", "instant"}

#: a run that propagated: to the far edge, or to a settled speed fit
RAN = {"completed", "steady"}


def reduced_speed(r, p):
    """V eta/(k d): the lattice's own dimensionless speed."""
    return r.V * p.eta / (p.k * p.d)


def assert_sound(r):
    assert r.stop_reason in FINITE_REASONS, (r.stop_reason, r.message)
    if r.stop_reason == "instant":
        assert r.V == math.inf
    else:
        assert math.isfinite(r.V) and r.V >= 0


# -- stiff ---------------------------------------------------------------------

def test_stiff_lattice_is_stable_at_the_default_step():
    """E = 1e4, eta = 1 (tau = 1e-4): the default step rule scales with eta/k."""
    stiff = RunParams(E=1e4, eta=1.0, L=10, W=100, a0=20, eps0=0.2)
    r = run_point(stiff, "standard", full_strip=True)
    assert_sound(r)
    assert r.stop_reason in RAN and r.V > 0
    assert r.dt == pytest.approx(0.5 * stiff.eta / (4 * stiff.k), rel=1e-12)
    # and it is the paper's-modulus run in other units (the symmetry of docs/physics.md)
    soft = stiff.with_(E=100.0, eta=80.0)
    r0 = run_point(soft, "standard", full_strip=True)
    assert reduced_speed(r, stiff) == pytest.approx(reduced_speed(r0, soft), rel=1e-9)


# -- the upper bound -----------------------------------------------------------

def test_cascade_at_0999_eps_c_terminates_in_order():
    p = RunParams(L=10, W=100, a0=20, eps0=0.999 * 0.35)
    sim = Simulation(p)
    for _ in range(200):
        code = sim.advance(max_steps=5000)
        if sim.completed or code == K.STOP_NONFINITE:
            break
    assert sim.completed
    ev = sim.events()
    assert np.all(np.diff(ev[:, K.EV_T]) >= 0), "breaks must be handled in time order"
    assert np.all(ev[:, K.EV_T] >= 0)
    r = run_point(p, "standard", full_strip=True)
    assert_sound(r)
    assert r.stop_reason in RAN
    slower = run_point(p.with_(eps0=0.9 * 0.35), "standard", full_strip=True)
    assert r.V > 3 * slower.V  # large, finite


def test_at_eps_c_is_instant():
    r = run_point(RunParams(L=10, W=100, a0=20, eps0=0.35), "standard")
    assert r.stop_reason == "instant" and r.V == math.inf and r.steps == 0


def test_windowed_cascade_near_eps_c_never_hangs():
    r = run_point(RunParams(L=10, W=100, a0=20, eps0=0.999 * 0.35), "preview",
                  max_tip=400)
    # the tip limit ends it ("limit") unless the speed fit settles first
    assert r.stop_reason in {"steady", "limit"}
    assert math.isfinite(r.V) and r.V > 0


# -- the lower bound -----------------------------------------------------------

@pytest.mark.parametrize("k1,expect", [(3.0, {"completed", "steady"}), (2.0, {"arrested"})])
def test_lower_bound(k1, expect):
    """Just above the lower bound (2.4 d/L asymptotically) a slow crack finishes
    in a bounded number of steps; just below, the run reports arrest."""
    L = 20
    p = RunParams(L=L, W=10 * L, a0=2 * L, eps0=0.35 * math.sqrt(k1 / L))
    r = run_point(p, "standard", full_strip=True)
    assert r.stop_reason in expect, (r.stop_reason, r.x_final)
    assert r.steps < 200_000
    if r.stop_reason == "arrested":
        assert r.V == 0.0 and r.breaks_stretch < 10
    else:
        assert 0 < r.V_over_V0 < 0.3  # slow


# -- fine and extreme strips ---------------------------------------------------

def test_fine_lattice_is_the_unit_lattice_rescaled():
    """d = 0.25: scaling d, L, W, a0 by lambda scales V by lambda^2 (docs/physics.md)."""
    unit = RunParams(d=1.0, L=12, W=120, a0=24, eps0=0.2)
    fine = RunParams(d=0.25, L=3, W=30, a0=6, eps0=0.2)
    ru = run_point(unit, "standard", full_strip=True)
    rf = run_point(fine, "standard", full_strip=True)
    assert_sound(rf)
    assert rf.V == pytest.approx(0.25**2 * ru.V, rel=1e-9)


def test_fine_lattice_d_025_runs():
    p = RunParams(d=0.25, L=5, W=40, a0=10, eps0=0.2)  # L/d = 20, W/d = 160
    r = run_point(p, "standard", full_strip=True)
    assert_sound(r)
    assert r.stop_reason in RAN and r.V > 0


def test_short_strip_L_over_d_10():
    p = RunParams(L=10, W=120, a0=20, eps0=0.2)
    r = run_point(p, "standard", full_strip=True)
    assert_sound(r)
    assert r.stop_reason in RAN and r.V > 0


def test_tall_strip_L_over_d_800():
    """L/d = 800 with a reduced width W = 80 (65k beads)."""
    p = RunParams(L=800, W=80, a0=16, eps0=0.2)
    r = run_point(p, "standard", full_strip=True)
    assert_sound(r)
    assert r.stop_reason in RAN and r.V > 0


def test_tall_strip_L_over_d_800_starts_soundly():
    """The default suite's part of the tall strip: stable, breaking, no NaN."""
    p = RunParams(L=800, W=40, a0=8, eps0=0.2)
    sim = Simulation(p)
    code = sim.advance(max_steps=1500)
    assert code != K.STOP_NONFINITE
    assert np.all(np.isfinite(sim.state.u))
    assert sim.tip_count > p.crack_cols


# -- property tests ------------------------------------------------------------

@st.composite
def lattices(draw):
    n = draw(st.integers(8, 12))
    E = draw(st.floats(1.0, 1e4))
    eta = draw(st.floats(0.1, 100.0))
    eps_c = draw(st.floats(0.05, 0.5))
    return dict(E=E, eta=eta, eps_c=eps_c, d=1.0, L=float(n), W=float(12 * n),
                a0=float(2 * n))


SETTINGS = settings(max_examples=4, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(base=lattices(), g=st.floats(0.35, 0.9), dg=st.floats(0.05, 0.3))
def test_random_parameters_finite_and_monotone(base, g, dg):
    """No NaN or inf; V/V0 does not decrease as G/G0 grows at fixed d/L."""
    g2 = min(g + dg, 0.97)
    out = []
    for gg in (g, g2):
        p = RunParams(**base, eps0=base["eps_c"] * math.sqrt(gg))
        r = run_point(p, "standard", full_strip=True)
        assert_sound(r)
        assert np.isfinite(r.V_err) or r.stop_reason == "arrested"
        out.append(r)
    (r1, r2) = out
    # same E, eta, d: the same V0; allow the fits' own uncertainty
    tol = 3 * (r1.V_err + r2.V_err) / r1.V0 + 1e-3 * r1.V_over_V0
    assert r2.V_over_V0 >= r1.V_over_V0 - tol


@SETTINGS
@given(base=lattices(), g=st.floats(0.2, 0.95))
def test_exact_symmetries(base, g):
    """V eta/(k d) is unchanged by (E, eta) -> (2E, 2eta) and by
    (E, eta, eps_c, eps0) -> (E, 3eta, 2eps_c, 2eps0), to 1e-9."""
    p = RunParams(**base, eps0=base["eps_c"] * math.sqrt(g))
    q1 = p.with_(E=2 * p.E, eta=2 * p.eta)
    q2 = p.with_(eta=3 * p.eta, eps_c=2 * p.eps_c, eps0=2 * p.eps0)
    rs = [run_point(q, "standard", full_strip=True) for q in (p, q1, q2)]
    for r in rs:
        assert_sound(r)
    assert len({r.stop_reason for r in rs}) == 1
    v = [reduced_speed(r, q) for r, q in zip(rs, (p, q1, q2))]
    assert v[1] == pytest.approx(v[0], rel=1e-9, abs=1e-300)
    assert v[2] == pytest.approx(v[0], rel=1e-9, abs=1e-300)
    assert rs[1].steps == rs[0].steps == rs[2].steps
