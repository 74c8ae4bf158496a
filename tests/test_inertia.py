"""Inertia: m u'' + eta u' = k lap u.

Measured (L = 20, W = 200, a0 = 40, E = 100, eta = 80, eps_c = 0.35, full
strip, the standard preset: its step follows the crack, V dt/d <= 0.05 in the
finer run of its Richardson pair): V / (d sqrt(k/m)) against eps0/eps_c

    m      0.6    0.75   0.85   0.9    0.95   0.97   0.99   0.999
    6.4    0.17   0.34   0.53   0.67   0.90   1.08   1.50   2.81
    64     0.55   0.76   0.93   1.04   1.24   1.40   1.79   3.05
    640    0.83   0.96   1.10   1.19   1.37   1.51   1.89   3.13
    6400   0.89   1.01   1.14   1.24   1.41   1.55   1.92   3.16

(overdamped, V eta/(k d): 0.68 ... 28.0).  Inertia cuts the divergence down to
a slow growth, and V sits near the wave speed over most of the range, but
close to eps_c the discrete lattice lets V exceed d sqrt(k/m): a bond loaded
within a fraction delta of its threshold needs only a small increment, which
the neighbour's near field delivers in a time ~ sqrt(delta) sqrt(m/k), so the
site-to-site time, not the continuum wave speed, bounds V.  The numbers are
converged in the step: at 0.99 and 0.999 eps_c the standard preset, the same
with a 4x smaller tip advance per step and the precise preset agree to 0.05 %;
a fixed dt_frac = 0.125 (up to 0.11 sites per step) reads them 0.7-1.4 % high.
"""

import math

import numpy as np
import pytest

from crackscope import kernels as K
from crackscope.params import RunParams
from crackscope.run import run_point
from crackscope.stepper import Effects, Simulation, reduced_stable_step, stable_dt

#: a run that propagated: to the far edge, or to a settled speed fit
RAN = {"completed", "steady"}


def wave_speed(p, m):
    return p.d * math.sqrt(p.k / m)


def small(eps0=0.2, L=10):
    return RunParams(L=L, W=10 * L, a0=2 * L, eps0=eps0)


def test_stable_step_formula():
    p = RunParams()
    assert stable_dt(p) == pytest.approx(p.euler_dt_max, rel=1e-15)
    for m in (0.1, 10.0, 1e4):
        h = stable_dt(p, m)
        assert 8 * p.k * h**2 - 2 * p.eta * h - 4 * m == pytest.approx(0.0, abs=1e-9 * m)
    # large mass: the wave CFL limit sqrt(m/(2k))
    assert stable_dt(p, 1e8) == pytest.approx(math.sqrt(1e8 / (2 * p.k)), rel=1e-3)
    assert reduced_stable_step(p, 0.0) == 0.25


@pytest.mark.parametrize("mass", [1e-3, 1.0, 100.0, 1e4])
def test_stable_at_the_step_limit(mass):
    """At dt_frac = 1 a rough state stays bounded and decays.  Overdamped the
    energy never grows; with heavy beads (h > eta/(4k)) U + K may rise a little
    step by step (the scheme keeps a modified energy), never by much."""
    p = small(eps0=0.01)
    sim = Simulation(p, effects=Effects(mass=mass, energy=True), dt_frac=1.0,
                     flaw=(0, 0))
    rng = np.random.default_rng(1)
    s = sim.state
    s.buf[:, 1:-1, 1:-1] += rng.normal(0, 1e-3, s.buf.shape[1:])[None, 1:-1, 1:-1]
    e = [sim.mechanical_energy()]
    for _ in range(40):
        sim.advance(max_steps=25)
        e.append(sim.mechanical_energy())
    assert np.all(np.isfinite(s.u))
    if sim.dt <= p.euler_dt_max:
        assert np.all(np.diff(e) <= 1e-12 * e[0])
    assert max(e) < 1.05 * e[0] and e[-1] < e[0]


def test_small_mass_matches_the_overdamped_engine():
    p = small(eps0=0.2, L=12)
    r0 = run_point(p, "standard", full_strip=True, start="homogeneous")  # as with mass
    for m, tol in ((1e-2, 2e-3), (1e-4, 2e-5)):
        r = run_point(p, "standard", full_strip=True, effects=Effects(mass=m))
        assert r.stop_reason == r0.stop_reason and r.stop_reason in RAN
        assert r.V == pytest.approx(r0.V, rel=tol)
        assert r.breaks_stretch == r0.breaks_stretch


def test_tiny_mass_events_match():
    p = small(eps0=0.25)
    a = Simulation(p)
    b = Simulation(p, effects=Effects(mass=1e-9))
    a.advance(max_steps=3000)
    b.advance(max_steps=3000)
    ea, eb = a.events(), b.events()
    assert len(ea) == len(eb) > 10
    np.testing.assert_array_equal(ea[:, K.EV_COL], eb[:, K.EV_COL])
    np.testing.assert_allclose(ea[:, K.EV_T], eb[:, K.EV_T], rtol=1e-6)


def test_inertia_step_convergence():
    p = small(eps0=0.3, L=12)
    v = [run_point(p, "standard", full_strip=True, dt_frac=f, effects=Effects(mass=64.0)).V
         for f in (0.5, 0.125)]
    assert v[0] == pytest.approx(v[1], rel=0.05)


def test_large_drive_stays_below_the_wave_speed():
    """eps0 = 0.85 eps_c (G/G0 = 0.72): the overdamped crack runs at 1.8 c,
    with the mass the crack stays below c = d sqrt(k/m)."""
    m = 64.0
    p = small(eps0=0.85 * 0.35, L=12)
    c = wave_speed(p, m)
    over = run_point(p, "standard", full_strip=True)
    r = run_point(p, "standard", full_strip=True, effects=Effects(mass=m))
    assert r.stop_reason in RAN
    assert over.V > 1.5 * c
    assert 0.8 * c < r.V < c


def test_near_eps_c_inertia_caps_the_divergence():
    """Close to eps_c the lattice lets V pass c (see the module doc), but the
    mass still holds it to a few c where the overdamped crack runs ~ 10x faster."""
    m = 64.0
    p = small(eps0=0.99 * 0.35, L=12)
    c = wave_speed(p, m)
    over = run_point(p, "standard", full_strip=True, dt_frac=0.125)
    r = run_point(p, "standard", full_strip=True, dt_frac=0.125, effects=Effects(mass=m))
    assert r.stop_reason in RAN
    assert 1.0 * c < r.V < 2.5 * c
    assert over.V > 4 * r.V


def test_saturation_table():
    """The module doc's table (m = 64 row), to 3 %."""
    m, row = 64.0, {0.6: 0.545, 0.75: 0.761, 0.85: 0.925, 0.9: 1.042, 0.95: 1.240,
                    0.97: 1.397, 0.99: 1.790, 0.999: 3.054}
    for ratio, want in row.items():
        p = RunParams(L=20, W=200, a0=40, eps0=0.35 * ratio)
        r = run_point(p, "standard", full_strip=True, effects=Effects(mass=m))
        assert not r.step_limited
        assert r.V / wave_speed(p, m) == pytest.approx(want, rel=0.03)
