"""The exact (Wiener-Hopf) solver at large L/d: its quadrature against its own
refinement, its limits against their closed forms, and its cost bounds."""

import math

import pytest

from crackscope import wiener_hopf as wh
from crackscope.steady import SteadyInputError, check_cost, limits, steady_for_G, steady_point

FINE = wh.Quadrature(periods=256).refined()


@pytest.mark.parametrize("n,c", [(10**4, 1e-6), (10**5, 1e-9), (10**5, 1e-3), (10**5, 0.1),
                                 pytest.param(10**6, 3.0, marks=pytest.mark.slow),
                                 pytest.param(10**6, 1e-6, marks=pytest.mark.slow),
                                 pytest.param(10**4, 1e-9, marks=pytest.mark.slow)])
def test_quadrature_converged_at_large_L(n, c):
    # every mesh refined (periods x 16, panels halved twice): S moves by < 1e-9
    assert wh.steady_tip_strain(c, n) == pytest.approx(wh.steady_tip_strain(c, n, FINE), rel=1e-9)


def test_period_average_converges_in_periods():
    # the averaged remainder with its leading correction: error ~ P^-3.4 (measured)
    S = [wh.steady_tip_strain(1e-3, 10**5, wh.Quadrature(periods=P)) for P in (8, 16, 32, 512)]
    errs = [abs(s / S[-1] - 1) for s in S[:-1]]
    assert errs[0] / errs[1] > 8 and errs[1] / errs[2] > 8
    assert errs[2] < 2e-10          # the default, 32 periods


def test_static_limit_closed_form():
    # GM -> 1 + sqrt 2 as L/d -> inf, approached as exp(-pi/(4n)) + O(n^-2)
    for n in (10**3, 10**4, 10**5, 10**6):
        k1 = limits(n)["k1"]
        assert k1 < wh.K1_LIMIT
        assert (wh.K1_LIMIT - k1) * n == pytest.approx(math.pi / 4 * wh.K1_LIMIT, rel=3e-3)
    lim = limits(10**6)
    assert lim["k2"] == pytest.approx(lim["k1"] ** -0.5, rel=1e-14)   # k1 = k2^-2 exactly
    assert lim["k2"] == pytest.approx(wh.K2_LIMIT, rel=1e-6)


@pytest.mark.parametrize("n", [11, 10**5])
def test_steady_tends_to_static_as_V_to_0(n):
    S0 = wh.static_tip_strain(n)
    # the approach is flat: G/G_lb - 1 ~ f(c n^2)/n, below 1e-11 for c n^2 < 0.5
    assert wh.steady_tip_strain(1e-6 / n**2, n) == pytest.approx(S0, rel=1e-10)
    S = [wh.steady_tip_strain(x / n**2, n) for x in (3.0, 10.0, 100.0, 1e4)]
    assert S0 > S[0] > S[1] > S[2] > S[3] > 1.0        # S falls with V: G rises
    assert (S0 / S[0]) ** 2 - 1 == pytest.approx(8.2e-3 / n, rel=0.05)


def test_fast_cracks_do_not_feel_L():
    # V/V0 >= 0.1: the curve is independent of L/d (to 1e-6 between 1e4 and 1e6)
    for c in (0.1, 1.0, 10.0):
        assert steady_point(10**6, c, method="wh").G_over_G0 == pytest.approx(
            steady_point(10**4, c, method="wh").G_over_G0, rel=1e-6)


def test_root_finding_near_the_lower_bound_at_large_L():
    n = 10**5
    lb = limits(n)["V_to_0"]["G_over_G0"]
    r = steady_for_G(n, 1.02 * lb)
    assert r.G_over_G0 == pytest.approx(1.02 * lb, rel=1e-9) and 0 < r.c < 1e-5
    assert steady_for_G(n, 0.999 * lb).V == 0.0


def test_cost_limits_name_field_and_rule(monkeypatch):
    cost = check_cost(10**5, 1e-9, "wh")
    assert cost["kernel_evaluations"] < 2e6 and cost["bytes"] < 2**27
    with pytest.raises(SteadyInputError, match=r"^L/d: the grid method .* GiB"):
        steady_point(10**5, 0.5, method="grid")
    from crackscope.steady import SteadyLimits

    with pytest.raises(SteadyInputError, match=r"^V: the exact solver would need"):
        steady_point(10**5, 1e-9, method="wh", limits=SteadyLimits(max_evaluations=1000))


def test_wide_strip_curve_is_linear_at_small_V():
    # (G/G0)/c -> (1 + sqrt 2)/2 with a square-root correction, independent of L/d for c L/d >> 1
    A0 = wh.K1_LIMIT / 2
    beta = [(A0 - wh.steady_tip_strain(c, 10**12) ** -2 / c) / math.sqrt(c)
            for c in (1e-10, 1e-9, 1e-8)]
    assert all(b == pytest.approx(0.9945, rel=1e-3) for b in beta)
    assert wh.steady_tip_strain(1e-6, 10**8) == pytest.approx(wh.steady_tip_strain(1e-6, 10**12),
                                                              rel=1e-9)


@pytest.mark.slow
def test_nu_falls_towards_1():
    from crackscope.scaling import exponent

    rows = [exponent(n) for n in (10**4, 10**6, 10**8)]
    for key in ("nu", "nu_all"):
        nus = [r[key] for r in rows]
        assert nus[0] > nus[1] > nus[2] > 1.0
    assert rows[-1]["nu"] < 1.01
    # the paper's rule: nu - 1 ~ (d/L)^(1/6) / ln(L/d) asymptotically (local power 0.23 here)
    a = math.log((rows[1]["nu"] - 1) / (rows[2]["nu"] - 1)) / math.log(100)
    assert 0.2 < a < 0.26
    # ... which the wide strip's two-term law G/G0 = A0 c - B c^1.5 accounts for (3 % at 1e8)
    from crackscope.scaling import wide_strip_nu

    assert wide_strip_nu(10**8) - 1 == pytest.approx(rows[-1]["nu"] - 1, rel=0.05)
