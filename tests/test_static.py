"""Static tip stress of the initial crack (static.py)."""

import math

import pytest

from crackscope.params import RunParams
from crackscope.static import semi_infinite_tip_strain, static_threshold, static_tip_stress


@pytest.mark.parametrize("L", [100, 200])
def test_k2_in_paper_range(L):
    # a0 = 2L and 2L of intact strip ahead: within 1e-4 of the semi-infinite value (1.5L ahead: 1e-5)
    r = static_tip_stress(RunParams(L=L, W=(4 if L < 200 else 3.5) * L, a0=2 * L, eps0=0.1))
    assert 0.62 <= r.k2 <= 0.67
    assert r.L_over_d == L
    assert r.column == 2 * L and r.row == RunParams(L=L).crack_row   # the tip bond
    assert r.sigma_M_over_sigma0 == pytest.approx(semi_infinite_tip_strain(L), rel=1e-4)


def test_exact_scaling_in_eps0_and_E():
    base = RunParams(L=20, W=80, a0=40, eps0=0.1, E=100.0)
    ref = static_tip_stress(base).sigma_M_over_sigma0
    for change in ({"eps0": 0.31}, {"E": 7.0}, {"E": 3e3, "eps0": 0.01}, {"eta": 1.0}):
        assert static_tip_stress(base.with_(**change)).sigma_M_over_sigma0 == pytest.approx(
            ref, rel=1e-12)


def test_intact_lattice_has_no_concentration():
    import crackscope.static as st
    p = RunParams(L=12, W=30, a0=5, eps0=0.2)
    u, ws = st._equilibrium(p.n, p.columns, p.crack_row, (0, 0), p.eps0 * p.d)
    import numpy as np
    e = np.diff(u, axis=1) * ws / (p.eps0 * p.d)
    assert np.max(e) == pytest.approx(1.0, rel=1e-12)
    assert np.min(e) == pytest.approx(1.0, rel=1e-12)


def test_threshold_is_inverse_square():
    p = RunParams(L=11, W=88, a0=33, eps0=0.1)
    assert static_threshold(p) == pytest.approx(static_tip_stress(p).sigma_M_over_sigma0 ** -2)
    # the paper's k1 = k2^-2 ~ 2.4
    assert static_threshold(RunParams(L=100, W=400, a0=200)) * 100 == pytest.approx(2.4, rel=0.03)


def test_sqrt_scaling_of_semi_infinite_value():
    k2 = [semi_infinite_tip_strain(n) / math.sqrt(n) for n in (100, 400, 1600)]
    assert k2[0] > k2[1] > k2[2] > 0.64
