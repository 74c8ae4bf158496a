"""Moving window, steady stop and precision: the speed work must not move V."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from crackscope.accuracy import PRESETS
from crackscope.observers.tip import fit_speed, tip_history
from crackscope.params import RunParams
from crackscope.run import run_point
from crackscope.stepper import Simulation, Window

L = 30
# one dt and no stated bound (so no step, window or dtype chosen for one): these tests are
# about the window
STD = PRESETS["standard"].with_(extrapolate=False, V_bound=math.inf)
LONG = STD.with_(steady_tol=None)  # windowed, no steady stop


def strip(eps0):
    return RunParams(L=L, W=20 * L, a0=2 * L, eps0=eps0)


@pytest.mark.parametrize("eps0", [0.1, 0.3])
def test_windowed_and_full_strip_agree(eps0):
    p = strip(eps0)
    full = run_point(p, LONG, full_strip=True)
    windowed = run_point(p, LONG, max_tip=p.columns - L)
    assert full.stop_reason == "completed" and windowed.stop_reason == "limit"
    assert windowed.V == pytest.approx(full.V, rel=3e-3)


# Run in a process of its own: tracemalloc counts every thread's allocations, and threads
# that other tests leave (servers, sessions) would otherwise add to the peaks.
MEMORY_OF_A_LONG_RUN = f"""
import json, tracemalloc
from crackscope.params import RunParams
from crackscope.stepper import Simulation, Window
p = RunParams(L={L}, W={6 * L}, a0={2 * L}, eps0=0.25)
sim = Simulation(p, window=Window())
shape = sim.state.buf.shape
sim.advance(max_steps=50)  # kernels loaded before counting
tracemalloc.start()
sim.advance(tip_stop=3 * p.columns)
first_peak = tracemalloc.get_traced_memory()[1]
tracemalloc.reset_peak()
sim.advance(tip_stop=6 * p.columns)
second_peak = tracemalloc.get_traced_memory()[1]
print(json.dumps(dict(first_peak=first_peak, second_peak=second_peak, columns=p.columns,
                      tips=sim.tip_count, same_shape=sim.state.buf.shape == shape)))
"""


def test_window_runs_past_the_nominal_width_without_growing():
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    out = subprocess.run([sys.executable, "-c", MEMORY_OF_A_LONG_RUN], env=env, check=True,
                         capture_output=True, text=True, timeout=300).stdout
    run = json.loads(out.splitlines()[-1])
    assert run["tips"] >= 6 * run["columns"]
    assert run["same_shape"]  # the lattice never grows
    assert run["second_peak"] < run["first_peak"] + 2_000_000  # only the (small) event log grows


def test_window_runs_past_the_nominal_width_without_drift():
    p = RunParams(L=L, W=6 * L, a0=2 * L, eps0=0.25)
    sim = Simulation(p, window=Window())
    sim.advance(tip_stop=6 * p.columns)
    assert sim.tip_count >= 6 * p.columns > p.columns
    t, x = tip_history(sim.events(), p.crack_cols, p.d)
    early = fit_speed(t[x <= 3 * p.W], x[x <= 3 * p.W], block=L / 4)
    keep = x >= 3 * p.W
    late = fit_speed(t[keep], x[keep], block=L / 4)
    assert late.V == pytest.approx(early.V, rel=2e-3)


@pytest.mark.parametrize("eps0", [0.1, 0.3])
def test_until_steady_within_its_own_uncertainty_of_a_long_run(eps0):
    p = strip(eps0)
    quick = run_point(p, STD, until_steady=0.002)
    long = run_point(p, LONG, max_tip=p.columns - L)
    assert quick.stop_reason == "steady"
    assert quick.steps < long.steps
    assert abs(quick.V - long.V) <= quick.V_err + 1e-9 * long.V


@pytest.mark.parametrize("eps0", [0.1, 0.3])
def test_float32_agrees_with_float64_within_the_stated_error(eps0):
    """docs/accuracy.md states float32 moves V by less than 1e-4 (relative)."""
    p = strip(eps0)
    v64 = run_point(p, LONG, max_tip=p.crack_cols + 8 * L).V
    v32 = run_point(p, LONG.with_(dtype="float32"), max_tip=p.crack_cols + 8 * L).V
    assert v32 == pytest.approx(v64, rel=1e-4)
    assert np.isfinite(v32)
