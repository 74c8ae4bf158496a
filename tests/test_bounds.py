"""Every stated error bound holds or the result is flagged: near a thin strip's lower bound
(the crack's elasticity amplifies the step's and the window's errors), where the step caps V,
and with a fixed step; and the bead limit counts what a run allocates."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from crackscope.accuracy import PRESETS
from crackscope.accuracy_table import LADDERS, measure, measure_point, strip
from crackscope.cli import main
from crackscope.footprint import RunRefused, check_memory
from crackscope.params import RunParams
from crackscope.run import preflight, run_point
from crackscope.scaling import fixed_exponent
from crackscope.steady import steady_for_G
from crackscope.stepper import Effects
from crackscope.steperror import (STEP_ERROR_PER_SITE, dtype_for_bound, elasticity,
                                  precision_error, step_error_per_site)

#: L/d = 11 just above its lower bound (G/G_lb = 1.0045, elasticity 66): the worst point
THIN = (11.0, 0.453)


def test_the_step_error_coefficient_grows_with_the_elasticity_near_the_lower_bound():
    slow, middle, top = (strip(11, r) for r in (0.453, 0.7, 0.99))
    assert elasticity(slow) > 20 * elasticity(middle)
    assert step_error_per_site(slow) > 1.7          # measured error/(V dt/d) there
    assert step_error_per_site(top) == STEP_ERROR_PER_SITE


@pytest.mark.parametrize("ratio", [0.453, 0.46])
def test_a_single_runs_step_error_is_within_its_coefficient(ratio):
    """Two fixed-step single runs: first order in dt, and error / (V dt/d) <= C."""
    p = strip(11, ratio)
    V_ref = steady_for_G(p, p.G_over_G0).V
    one = PRESETS["standard"].with_(extrapolate=False, sites_per_step=None, steady_tol=0.001)
    errs = []
    for dt_frac in (0.5, 0.25):
        r = run_point(p, one, dt_frac=dt_frac)
        errs.append((r.V / V_ref - 1) / r.sites_per_step)
        assert r.step_limited or abs(r.V / V_ref - 1) <= r.step_bound
    assert errs[0] > 0.5 and errs[1] > 0.5          # the old 1/2 did not bound it
    assert all(e <= step_error_per_site(p) for e in errs)


@pytest.mark.parametrize("preset", list(PRESETS))
def test_every_preset_holds_its_bound_at_the_thin_strips_lower_bound(preset):
    row = measure_point(*THIN, PRESETS[preset])
    assert row.stop_reason == "steady"
    assert row.holds, row


def test_float32_gives_way_where_it_cannot_resolve_the_distance_to_threshold():
    """preview (float32) at 0.9999 eps_c on the paper's strip read -31 % against its 5 %."""
    row = measure_point(200.0, 0.9999, PRESETS["preview"])
    assert row.stop_reason == "steady" and abs(row.rel_error) <= PRESETS["preview"].V_bound
    p = strip(200, 0.9999)
    assert precision_error(p, np.float32) > 0.2 > precision_error(p, np.float64) * 1e6
    assert dtype_for_bound(strip(20, 0.998), PRESETS["preview"]).dtype == "float32"


def test_no_bound_is_stated_where_the_step_sets_V():
    p = RunParams(L=20, W=160, a0=40, eps0=0.35 * 0.9997)
    fixed = PRESETS["preview"].with_(sites_per_step=None)
    r = run_point(p, fixed, dt_frac=0.5)
    V_ref = steady_for_G(p, p.G_over_G0).V
    assert r.V_over_V0 == pytest.approx(8.0, rel=1e-3)   # d/dt
    assert abs(r.V / V_ref - 1) > 0.5                     # so 1/2 V dt/d is no bound
    assert r.step_limited and math.isinf(r.step_bound) and math.isinf(r.V_err)


def test_fixed_step_is_one_run_at_the_given_step(capsys):
    args = ["run", "--L", "11", "--W", "88", "--a0", "22", "--eps0", "0.25",
            "--accuracy", "standard", "--fixed-step", "--dt-frac", "0.5", "--json",
            "--no-progress"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    p = RunParams(L=11, W=88, a0=22, eps0=0.25)
    assert out["dt"] == pytest.approx(0.5 * p.euler_dt_max)
    assert out["V_dt"] is None and out["dt_pair"] is None
    assert "one run at dt_frac 0.5, no Richardson pair" in out["message"]


def test_the_bead_limit_counts_the_moving_window_not_the_strip():
    p = RunParams(L=1600, W=6400, a0=1600, eps0=0.2)     # 10.2 M beads in the strip
    assert p.beads > 6_000_000
    est = preflight(p, "quick", memory_budget=8 << 30)
    assert est["columns"] * est["rows"] <= 6_000_000
    with pytest.raises(RunRefused, match="beads exceeds the limit"):
        check_memory(p, dtype="float64", effects=Effects(), window=None, budget=1 << 40)
    with pytest.raises(ValueError, match="narrowest moving window"):
        RunParams(L=2400, W=9600, a0=2400)               # even preview's window is too big


def test_the_fixed_window_is_undefined_below_the_lower_bound():
    # at L/d = 100 the lower bound, G/G0 = 0.024, lies above the window's 0.02
    assert fixed_exponent(100, [1.0] * 7)["nu"] is None


@pytest.mark.slow
@pytest.mark.parametrize("L", [11.0, 50.0, 200.0])
def test_the_bounds_ladder_every_preset_every_point(L):
    """From just above the lower bound to 0.9999 eps_c, every preset: within its stated bound
    or flagged (L/d = 11: about a minute, 50: ten, 200: hours, near its lower bound)."""
    rows = measure(replace(LADDERS["bounds"], L=L, more_L=()))
    bad = [r for r in rows if not r.holds]
    assert not bad, bad


@pytest.mark.slow
def test_thin_strip_nu_by_both_windows():
    from crackscope.reproduce.tasks import exponent, steady_G
    from crackscope.scaling import fixed_G

    n = 10**4
    fixed = fixed_exponent(n, steady_G({"n": n, "G": fixed_G()})["c"])
    assert fixed["nu_ends"] == pytest.approx(1.1287, abs=2e-4)
    assert fixed["nu"] == pytest.approx(1.1174, abs=2e-4)
    assert exponent({"n": n})["nu"] == pytest.approx(1.0617, abs=2e-4)
