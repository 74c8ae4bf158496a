"""Steady travelling-wave solver (steady.py) against the static solution,
its own discretisation, and the time-stepping engine."""

import json
import math

import numpy as np
import pytest

from crackscope.cli import main
from crackscope.params import RunParams
from crackscope.static import semi_infinite_tip_strain, static_threshold
from crackscope.steady import (SteadyInputError, STEADY_MAX_BYTES, limits, richardson, solve_grid,
                               steady_for_G, steady_point, tip_strain_wh)
from crackscope.steady_grid import grid_bytes
from crackscope.stepper import Simulation, Window


# -- the two solvers agree --------------------------------------------------------
@pytest.mark.parametrize("c", [0.02, 0.3, 3.0])
def test_grid_richardson_matches_exact(c):
    r = steady_point(11, c, M=8, levels=3, method="grid")
    assert r.admissible
    assert r.S == pytest.approx(r.S_wh, rel=2e-5)


def test_first_order_convergence_in_h():
    vals = [solve_grid(0.3, 11, M, 22, 22).S for M in (4, 8, 16, 32)]
    ex, order = richardson(vals[1:])
    assert 0.95 < order < 1.1               # first-order upwind
    errs = [abs(v - tip_strain_wh(0.3, 11)) for v in vals]
    assert all(0.45 < b / a < 0.55 for a, b in zip(errs, errs[1:]))


def test_insensitive_to_truncation():
    ref = solve_grid(0.3, 11, 8, 44, 44).S
    assert solve_grid(0.3, 11, 8, 22, 22).S == pytest.approx(ref, rel=1e-6)
    assert solve_grid(0.3, 11, 8, 33, 22).S == pytest.approx(ref, rel=1e-6)


def test_even_n_full_solve_matches_exact():
    r = steady_point(12, 0.5, M=4, levels=3, method="grid")
    assert r.S == pytest.approx(r.S_wh, rel=1e-4)


# -- limits ------------------------------------------------------------------------
@pytest.mark.parametrize("n", [11, 50])
def test_slow_limit_is_static_threshold(n):
    p = RunParams(L=n, W=5 * n, a0=2 * n)
    r = steady_point(p, p.V0 * 1e-3, method="wh")
    assert r.G_over_G0 == pytest.approx(static_threshold(p), rel=1e-2)
    # exact limit: at c = 1e-3 still 7e-5 above it for n = 50 (the approach scales with c n^2)
    assert r.G_over_G0 == pytest.approx(semi_infinite_tip_strain(n) ** -2, rel=1e-3)
    assert limits(p)["V_to_0"]["G_over_G0"] == pytest.approx(static_threshold(p), rel=1e-4)


def test_grid_slow_limit():
    r = steady_point(11, 0.005, M=4, method="grid")
    assert r.G_over_G0 == pytest.approx(semi_infinite_tip_strain(11) ** -2, rel=1e-3)


def test_fast_limit():
    assert tip_strain_wh(1e3, 50) == pytest.approx(1.0, abs=2e-3)
    assert steady_point(11, math.inf).G_over_G0 == 1.0


def test_monotone_and_root_finding():
    cs = [0.01, 0.1, 1.0, 10.0]
    G = [steady_point(50, c, method="wh").G_over_G0 for c in cs]
    assert all(a < b for a, b in zip(G, G[1:]))
    r = steady_for_G(50, 0.3)
    assert r.G_over_G0 == pytest.approx(0.3, rel=1e-8)
    assert steady_for_G(50, 0.01).V == 0.0          # below the static bound


def test_an_L_over_d_alone_means_V_in_units_of_d_k_over_eta():
    r = steady_point(50, 0.3, method="wh")
    assert r.c == 0.3 and r.V_over_V0 == 0.3
    assert r.G_over_G0 == pytest.approx(tip_strain_wh(0.3, 50) ** -2, rel=1e-14)


def test_units_follow_params():
    p = RunParams(E=100, eta=80, d=1.0, L=11, W=88, a0=33)
    a = steady_point(p, 0.5, method="wh")
    b = steady_point(p.with_(E=50, eta=40), 0.5, method="wh")   # same k/eta
    assert a.G_over_G0 == pytest.approx(b.G_over_G0, rel=1e-12)
    assert a.c == pytest.approx(0.5 * 80 / 100)
    assert a.V_over_V0 == pytest.approx(0.5 / p.V0)


# -- CLI ---------------------------------------------------------------------------
def test_cli_json(capsys):
    assert main(["steady", "--V", "0.5", "--L", "11", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("V", "G_over_G0", "eps0_over_epsc", "admissible"):
        assert key in out
    assert out["admissible"] is True


@pytest.mark.parametrize("argv", [["--V", "-1", "--json"], ["--V", "abc"], ["--L", "3", "--V", "1"],
                                  [], ["--V", "1", "--bogus"]])
def test_cli_bad_input(argv, capsys):
    assert main(["steady", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_cli_accepts_L_100000(capsys):
    assert main(["steady", "--G-over-G0", "0.01", "--L", "100000", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["L_over_d"] == 100000 and out["G_over_G0"] == pytest.approx(0.01, rel=1e-9)
    assert main(["steady", "--limits", "--L", "100000", "--json"]) == 0
    lim = json.loads(capsys.readouterr().out)
    assert lim["k1"] == pytest.approx(1 + 2**0.5, rel=1e-5) and lim["k2"] == pytest.approx(
        lim["k1"] ** -0.5)
    assert main(["steady", "--V", "1e-12", "--L", "100000", "--json"]) == 0   # c n^2 < 0.01
    slow = json.loads(capsys.readouterr().out)
    assert slow["G_over_G0"] == pytest.approx(lim["V_to_0"]["G_over_G0"], rel=1e-9)


@pytest.mark.parametrize("argv,needle", [
    (["steady", "--V", "0.5", "--L", "100000", "--method", "grid"], "L/d: the grid method"),
    (["steady", "--limits", "--L", "100000", "--W", "800000", "--a0", "200000"], "beads"),
    (["steady", "--V", "0.5", "--W", "800"], "only with --limits"),
    (["run", "--L", "100000", "--eps0", "0.2"], "beads exceeds the limit"),
    (["static", "--L", "100000"], "beads exceeds the limit"),
])
def test_cli_refuses_a_lattice_of_L_100000(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err


def test_cli_limits_with_a_finite_lattice(capsys):
    assert main(["steady", "--limits", "--L", "50", "--W", "200", "--a0", "100", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    # a0 = 2L, 2L ahead: the finite lattice within 1e-4 of the semi-infinite strip
    assert out["finite_lattice"]["k2"] == pytest.approx(out["k2"], rel=1e-4)


def test_grid_memory_estimate_bounds_the_limit():
    from crackscope.steady import SteadyLimits

    small = SteadyLimits(max_bytes=2**24)   # 16 MiB
    with pytest.raises(SteadyInputError, match="GiB for its LU factors"):
        steady_point(21, 0.3, method="grid", limits=small)
    assert steady_point(21, 0.3, method="wh", limits=small).G_over_G0 > 0  # wh needs far less


@pytest.mark.slow
def test_grid_agrees_with_exact_at_the_largest_L_it_reaches():
    """The largest odd L/d whose grid (M = 4, 8) fits the default memory limit."""
    n = 11
    while grid_bytes(n + 2, 8, 2 * (n + 2), 2 * (n + 2)) <= STEADY_MAX_BYTES:
        n += 2
    assert n >= 101
    r = steady_point(n, 0.05, M=4, levels=2, method="grid")
    assert r.admissible
    # first-order upwind converges to the exact value (measured at L/d = 101: errors 1.25e-2,
    # 6.0e-3 at M = 4, 8; Richardson 4.5e-4); three levels would need M = 16, past the limit
    e4, e8 = (abs(s / r.S_wh - 1) for s in r.S_by_M)
    assert 1.8 < e4 / e8 < 2.3
    assert abs(r.S / r.S_wh - 1) < e8 / 8


# -- against the time-stepping engine ----------------------------------------------
def engine_V(p, dt_frac, travel_L=10, fit_L=3):
    """Steady V from the engine: mean break interval over the last fit_L*L breaks."""
    sim = Simulation(p, dt_frac=dt_frac, window=Window(3.0, 2.0, 0.5))
    sim.advance(tip_stop=p.crack_cols + int(travel_L * p.n))
    ev = sim.events()
    assert np.all(ev[:, 1] == 0) and np.all(ev[:, 3] == p.crack_row)  # only the crack layer
    t = ev[-int(fit_L * p.n):, 0]
    iv = np.diff(t)
    h = len(iv) // 2
    assert abs(iv[:h].mean() / iv[h:].mean() - 1) < 1e-4    # steady: no drift
    return p.d / iv.mean()


def engine_extrapolated_V(p):
    V = [engine_V(p, f) for f in (0.5, 0.25, 0.125)]
    r1 = [2 * b - a for a, b in zip(V, V[1:])]
    return (4 * r1[1] - r1[0]) / 3


def _compare(n, G):
    p = RunParams(L=n, W=20 * n, a0=3 * n, eps0=0.35 * math.sqrt(G))
    V = engine_extrapolated_V(p)
    r = steady_point(p, V, method="wh")
    assert r.G_over_G0 == pytest.approx(G, rel=5e-3)
    return r


def test_engine_agreement_middle_L11():
    r = _compare(11, 0.5)
    assert r.G_over_G0 == pytest.approx(0.5, rel=1e-4)     # measured: 4e-6


@pytest.mark.slow
@pytest.mark.parametrize("n,G", [(11, 0.21), (11, 0.85), (50, 0.07), (50, 0.3), (50, 0.85)])
def test_engine_agreement(n, G):
    _compare(n, G)
