"""Starts that skip the transient (starts.py): their fields, and V against the paper's start."""

import math

import numpy as np
import pytest

from crackscope.params import RunParams
from crackscope.run import run_point
from crackscope.starts import start_field, travelling_wave
from crackscope.static import _equilibrium
from crackscope.steady import steady_for_G
from crackscope.steady_grid import solve_grid
from crackscope.stepper import Effects, Simulation


@pytest.mark.parametrize("n", [20, 21])
def test_relaxed_field_is_the_static_equilibrium_of_the_cracked_lattice(n):
    m = n // 2 - 1 if n % 2 == 0 else (n - 1) // 2
    f = travelling_wave(0.0, n, m, 90, 40)
    u, _ = _equilibrium(n, 90, m, (0, 40), 1.0)
    assert np.abs(f - u).max() < 1e-8 * n


def test_steady_field_solves_the_grid_solvers_equations():
    """At one grid point per site the field is solve_grid's (M = 1, its homogeneous far
    edge put far away, where the free edge of the start's lattice sees the same field)."""
    n, behind, c = 20, 40, 0.7
    g = solve_grid(c, n, 1, behind, 2000, keep_field=True)
    f = travelling_wave(c, n, n // 2 - 1, behind + 2001, behind)
    assert np.abs(f[:200] - g.f.T[:200]).max() < 1e-7 * n


def test_steady_start_puts_the_tip_bond_near_threshold_at_the_solvers_speed():
    p = RunParams(L=40, W=320, a0=80, eps0=0.2)
    sf = start_field(p, "steady", 130, 80)
    assert sf.V == pytest.approx(steady_for_G(p, p.G_over_G0).V, rel=1e-5)
    assert 0.85 < sf.tip_strain <= 1.05        # the one-point-per-site field's own tip strain
    assert sf.u.shape == (130, 41)
    assert np.all(np.diff(sf.u, axis=1)[80:, :] < p.threshold)  # nothing ahead over threshold


# eps0 near the lower bound (G/G0 = 1.7 x 2.4 d/L), in the middle, near eps_c
@pytest.mark.parametrize("eps0", [0.112, 0.2, 0.345])
def test_steady_start_gives_the_paper_starts_V_within_the_preset_bound(eps0):
    p = RunParams(L=40, W=320, a0=80, eps0=eps0)
    exact = steady_for_G(p, p.G_over_G0).V
    paper = run_point(p, "standard", start="homogeneous")
    fast = run_point(p, "standard", start="steady")
    assert paper.stop_reason == fast.stop_reason == "steady"
    assert fast.start == "steady" and paper.start == "homogeneous"
    assert abs(fast.V / paper.V - 1) < 0.005
    assert abs(fast.V / exact - 1) < 0.005
    assert fast.t_steady < paper.t_steady       # the transient is (mostly) skipped
    assert fast.steps <= paper.steps


def test_below_the_lower_bound_the_relaxed_start_is_arrested_at_once():
    p = RunParams(L=40, W=320, a0=80, eps0=0.08)      # G/G0 = 0.052 < 2.4 / 40
    paper = run_point(p, "standard")
    for start in ("relaxed", "steady"):
        r = run_point(p, "standard", start=start)
        assert r.stop_reason == paper.stop_reason == "arrested"
        assert r.steps == 0 and r.V == 0.0 and "equilibrium" in r.message


def test_relaxed_start_is_a_fixed_point_below_threshold():
    """The static field stays put under the dynamics (what the instant arrest relies on)."""
    p = RunParams(L=20, W=80, a0=20, eps0=0.1)
    sim = Simulation(p, start="relaxed")
    u0 = sim.state.u.copy()
    sim.advance(max_steps=2000)
    assert sim.breaks == (0, 0)
    assert np.abs(sim.state.u - u0).max() < 1e-9 * p.eps0 * p.L


def test_starts_refuse_what_they_cannot_start():
    p = RunParams(L=20, W=80, a0=20, eps0=0.2)
    with pytest.raises(ValueError, match="start must be one of"):
        run_point(p, "preview", start="warm")
    with pytest.raises(ValueError, match="mass = 0"):
        Simulation(p, start="steady", effects=Effects(mass=1.0))
    with pytest.raises(ValueError, match="no flaw"):
        Simulation(p, start="relaxed", flaw=(5, 10))
    assert math.isinf(run_point(p.with_(eps0=0.35), "preview", start="steady").V)


@pytest.mark.slow
@pytest.mark.parametrize("eps0", [0.05, 0.2, 0.34])
def test_paper_size_steady_start_agrees_with_the_paper_start(eps0):
    """The paper's strip: slow (1.7 x the lower bound), middle and near eps_c.  The slow
    crack is where the start pays (measured: 67,640 steps against 189,088); near eps_c the
    transient is short from either start, and the steady stop came later (7,990 against
    7,115 at 0.34)."""
    p = RunParams(eps0=eps0)
    paper = run_point(p, "standard", start="homogeneous")
    fast = run_point(p, "standard", start="steady")
    assert paper.stop_reason == fast.stop_reason == "steady"
    assert abs(fast.V / paper.V - 1) < 0.005
    assert fast.steps <= (0.5 if eps0 < 0.1 else 1.25) * paper.steps


def test_a_point_at_eps_c_is_instant_from_every_start():
    p = RunParams(L=20, W=80, a0=20, eps0=0.35)
    for preset in ("quick", "standard"):
        r = run_point(p, preset)
        assert r.stop_reason == "instant" and r.start == "steady" and r.steps == 0


def test_a_steady_start_point_needs_neither_scipy_optimize_nor_scipy_sparse():
    """Their imports were most of a V point's own time in a fresh process (0.5 s and
    0.27 s of about 1 s); the start's root and bond forces use crackscope's own."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    code = ("import sys; from crackscope.params import RunParams; "
            "from crackscope.run import run_point; "
            "r = run_point(RunParams(L=20, W=160, a0=40, eps0=0.2), 'quick'); "
            "assert r.start == 'steady' and r.stop_reason == 'steady', r; "
            "print(sorted(m for m in sys.modules if m.startswith(('scipy.optimize', "
            "'scipy.sparse'))))")
    backend = Path(__file__).resolve().parents[1] / "backend"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": str(backend)}, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "[]"


@pytest.mark.parametrize("eps0", [0.2, 0.34])
def test_paper_size_steady_start_fits_over_short_blocks(eps0):
    """From the steady start the speed fit's blocks are L/32 (its transient is a few
    sites): at the paper's size the quick point meets its bound against the exact solver
    in about a quarter of the steps the default L/8 blocks take, with the same V."""
    from crackscope.accuracy import PRESETS

    p = RunParams(eps0=eps0)
    exact = steady_for_G(p, p.G_over_G0).V
    short = run_point(p, "quick")
    assert short.stop_reason == "steady" and short.start == "steady"
    assert abs(short.V / exact - 1) <= PRESETS["quick"].V_bound
    assert abs(short.V - exact) <= 3 * short.V_err
    default = run_point(p, PRESETS["quick"].with_(steady_block_L=None))
    assert default.stop_reason == "steady"
    assert abs(short.V / default.V - 1) < 0.005
    assert default.steps > 3 * short.steps
