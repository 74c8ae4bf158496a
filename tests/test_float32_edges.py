"""float32 at the edges: the event buffer at its last row, the smallest time step the
parameter bounds allow, and the edge of ``footprint.check_numbers``.

A break that stops the compiled loop (the tip at the window's shift line) and fills the
event buffer with the same event once left the buffer full for the next call, whose next
break was written one row past its end: a heap overwrite (a segfault or "double free"
later).  Runs with a buffer of a few rows must now keep every event of a run with a
large one, in order."""

from __future__ import annotations

import numpy as np
import pytest

from crackscope import kernels as K
from crackscope.footprint import RunRefused
from crackscope.params import RunParams
from crackscope.run import run_point
from crackscope.stepper import Effects, Simulation, Window, reduced_stable_step

SMALL = dict(L=10, W=60, a0=10, eps0=0.3)
#: float32's smallest normal number / epsilon: the least step check_numbers lets through
F32_EDGE = float(np.finfo(np.float32).tiny / np.finfo(np.float32).eps)


class Probe(Simulation):
    """Notes the event count at each window shift (the kernel returned for it)."""

    def __init__(self, *a, **kw):
        self.at_shift: list[int] = []
        super().__init__(*a, **kw)

    def _shift(self) -> None:
        self.at_shift.append(int(self.state.ist[K.NEV]))
        super()._shift()


def windowed_events(capacity: int, calls: int = 60) -> tuple[np.ndarray, list[int]]:
    sim = Probe(RunParams(**SMALL), dtype=np.float32, window=Window(2.0, 1.0),
                event_capacity=capacity)
    for _ in range(calls):
        sim.advance(max_steps=2000)
        assert int(sim.state.ist[K.NEV]) <= capacity
    return sim.events(), sim.at_shift


@pytest.mark.parametrize("capacity", [2, 3, 5])
def test_a_tiny_event_buffer_keeps_every_event_and_is_never_overrun(capacity):
    ref, _ = windowed_events(4096)
    got, at_shift = windowed_events(capacity)
    assert len(ref) > 1000 and len(at_shift) > 100  # many breaks and shifts
    assert max(at_shift) <= capacity
    assert got.shape == ref.shape
    np.testing.assert_array_equal(got, ref)


def tau_params(tau: float, **extra) -> RunParams:
    """The paper's lattice with the time unit eta/k = tau (k = E d = 1)."""
    return RunParams(**{**SMALL, "E": 1.0, "d": 1.0, "eta": tau, **extra})


def test_float32_at_the_smallest_step_the_bounds_allow_runs_like_eta_1():
    """eta/k = 1e-30, the bounds' smallest time unit: preview's float32 step is 2.25e-31,
    above the edge of check_numbers (9.9e-32); the run is the eta = 1 run scaled (the
    reduced step is the same, so the fields step identically)."""
    small = tau_params(1e-30)
    sim = Simulation(small, dt_frac=0.9, dtype=np.float32, window=Window(1.0, 0.5))
    assert F32_EDGE < sim.dt < 3e-31
    ref = run_point(tau_params(1.0, eps0=0.2), "preview")
    got = run_point(tau_params(1e-30, eps0=0.2), "preview")
    assert ref.stop_reason == got.stop_reason == "steady"
    assert np.isfinite(got.V_over_V0) and got.V_over_V0 > 0
    assert got.V_over_V0 == pytest.approx(ref.V_over_V0, rel=1e-6)


@pytest.mark.parametrize("reduced_mass", [0.0, 0.5])
@pytest.mark.parametrize("scale", [1.5, 0.7])
def test_float32_either_side_of_the_edge_of_check_numbers(scale, reduced_mass):
    """The step placed at 1.5x and 0.7x the edge, overdamped and with inertia (reduced
    mass M = m k/eta^2 held): a finite run above, a refusal naming the step and the
    field below (the parameter bounds bypassed to get there)."""
    hc = 0.9 * reduced_stable_step(tau_params(1.0), reduced_mass)  # M alone fixes it
    tau = scale * F32_EDGE / hc
    p = RunParams.model_construct(**{**tau_params(1.0).model_dump(), "eta": tau})
    effects = Effects(mass=reduced_mass * tau**2)
    make = lambda dtype: Simulation(p, dt_frac=0.9, dtype=dtype, effects=effects,  # noqa: E731
                                    window=Window(1.0, 0.5))
    if scale > 1:
        sim = make(np.float32)
        assert sim.hc == pytest.approx(hc) and sim.dt == pytest.approx(scale * F32_EDGE)
        for _ in range(20):
            assert sim.advance(max_steps=2000) != K.STOP_NONFINITE
        assert sim.tip_count > p.crack_cols and np.isfinite(sim.state.buf).all()
        assert np.isfinite(sim.t) and sim.t > 0
    else:
        with pytest.raises(RunRefused, match="time step dt.*underflows float32.*change eta"):
            make(np.float32)
        make(np.float64)  # float64 holds it


def test_subnormal_float32_strains_are_refused():
    """eps0 d below float32's normal range would step subnormal fields (or none)."""
    base = tau_params(1.0)
    p = RunParams.model_construct(**{**base.model_dump(), "eps0": 1e-40, "eps_c": 1e-39})
    with pytest.raises(RunRefused, match="underflows float32"):
        Simulation(p, dtype=np.float32, window=Window(1.0, 0.5))
