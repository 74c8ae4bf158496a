"""Physics of the time-stepping engine: invariants, symmetries, convergence, bounds."""

import math

import numpy as np
import pytest

from crackscope import kernels as K
from crackscope.accuracy import PRESETS
from crackscope.lattice import elastic_energy
from crackscope.observers.tip import tip_history
from crackscope.params import RunParams
from crackscope.run import run_point
from crackscope.steady import steady_for_G
from crackscope.trackers import arrest_time
from crackscope.stepper import Effects, Simulation


@pytest.mark.parametrize("eps0", [0.01, 0.2, 0.349])
def test_intact_lattice_stays_homogeneous(eps0):
    p = RunParams(L=16, W=40, a0=8, eps0=eps0)
    sim = Simulation(p, flaw=(0, 0))
    sim.advance(max_steps=3000)
    j = np.arange(p.n + 1)
    want = np.broadcast_to(eps0 * p.d * j, sim.state.u.shape)
    np.testing.assert_allclose(sim.state.u, want, rtol=0, atol=1e-13)
    assert sim.breaks == (0, 0)


def test_energy_never_increases_without_breaking():
    p = RunParams(L=20, W=80, a0=30, eps0=0.1, eps_c=50.0)  # threshold out of reach
    sim = Simulation(p, dt_frac=0.9)
    energies = [elastic_energy(sim.state, p.k)]
    for _ in range(60):
        sim.advance(max_steps=25)
        energies.append(elastic_energy(sim.state, p.k))
    e = np.array(energies)
    assert sim.breaks == (0, 0)
    assert np.all(np.diff(e) <= 1e-12 * e[0])
    assert e[-1] < 0.97 * e[0]  # the crack faces relaxed: energy really went somewhere


FULL = PRESETS["standard"].with_(window=None, steady_tol=None, extrapolate=False)  # edge to edge


def scaled_speed(p, **kw):
    r = run_point(p, FULL, dt_frac=0.5, **kw)
    assert r.stop_reason == "completed"
    return r.V * p.eta / (p.k * p.d)


def test_exact_symmetries():
    base = RunParams(L=20, W=140, a0=30, eps0=0.22)
    ref = scaled_speed(base)
    both = scaled_speed(base.with_(E=2 * base.E, eta=2 * base.eta))
    assert both == pytest.approx(ref, rel=1e-9)
    rescaled = scaled_speed(base.with_(eta=3 * base.eta, eps_c=2 * base.eps_c, eps0=2 * base.eps0))
    assert rescaled == pytest.approx(ref, rel=1e-9)


def mean_speed(p, dt_frac, x1, x2):
    """Speed between two fixed tip positions: smooth in dt, no fit window."""
    sim = Simulation(p, dt_frac=dt_frac)
    sim.advance(tip_stop=int(x2 / p.d) + 1)
    t, x = tip_history(sim.events(), p.crack_cols, p.d)
    return (x2 - x1) / (np.interp(x2, x, t) - np.interp(x1, x, t))


def test_speed_converges_at_first_order_in_dt():
    p = RunParams(L=20, W=200, a0=30, eps0=0.2)
    v = [mean_speed(p, f, 80.0, 150.0) for f in (0.8, 0.4, 0.2, 0.1)]
    d = np.abs(np.diff(v))
    orders = np.log2(d[:-1] / d[1:])
    print("V:", v, "observed orders:", orders)
    assert np.all(d[1:] < d[:-1])
    assert np.all((orders > 0.8) & (orders < 1.25))


def test_instant_above_threshold():
    r = run_point(RunParams(eps0=0.35))
    assert r.stop_reason == "instant" and math.isinf(r.V) and r.steps == 0


def test_non_finite_state_stops_the_run(small):
    sim = Simulation(small)
    sim.state.u[10, 5] = np.nan
    assert sim.advance(max_steps=10_000) == K.STOP_NONFINITE
    assert sim.steps <= K.NONFINITE_EVERY * 4


def test_full_strip_run_completes_and_counts_breaks(small):
    r = run_point(small, FULL)
    assert r.stop_reason == "completed"
    assert r.x_final == small.W + small.d
    assert r.breaks_stretch >= small.columns - small.crack_cols
    assert r.V > 0 and r.V_err < 0.05 * r.V


def test_crack_layer_only_breaks_nothing_else():
    p = RunParams(L=20, W=120, a0=30, eps0=0.33)
    r = run_point(p, FULL, effects=Effects(all_bonds=False))
    assert r.stop_reason == "completed"
    assert r.breaks_stretch == p.columns - p.crack_cols and r.breaks_shear == 0


LOWER = RunParams(L=100, W=250, a0=100)  # ligament 1.5 L: enough for the tip field


def test_below_lower_bound_arrests():
    p = LOWER.with_(eps0=LOWER.eps_c * math.sqrt(1.5 * LOWER.d / LOWER.L))
    r = run_point(p, "standard", full_strip=True, start="homogeneous")
    assert r.stop_reason == "arrested" and r.V == 0.0
    due, rule = arrest_time(p, moved=False)  # no steady crack: a few bonds' time, not L²
    assert rule == "below_bound" and due <= r.sim_time < p.relaxation_time
    # the preset's start is the static equilibrium here, below threshold: arrested at once
    fast = run_point(p, "standard", full_strip=True)
    assert fast.stop_reason == "arrested" and fast.steps == 0


def test_above_lower_bound_propagates():
    """From the paper's start: the steady start would presuppose the solver's V > 0."""
    p = LOWER.with_(eps0=LOWER.eps_c * math.sqrt(4.0 * LOWER.d / LOWER.L))
    r = run_point(p, "standard", full_strip=True, max_tip=p.crack_cols + 100,
                  start="homogeneous")
    assert r.stop_reason in ("steady", "limit")
    assert r.x_final >= p.a0 + 100 and r.V > 0
    assert r.sim_time < p.relaxation_time


def test_standard_extrapolates_in_dt_and_beats_either_step():
    p = RunParams(L=20, W=200, a0=30, eps0=0.25)
    single = PRESETS["standard"].with_(window=None, steady_tol=None, extrapolate=False,
                                       sites_per_step=None)  # a fixed step: the pair is exact
    v = {f: run_point(p, single, dt_frac=f, max_tip=150).V for f in (0.5, 0.25, 0.125)}
    reference = 2 * v[0.125] - v[0.25]
    r = run_point(p, single.with_(extrapolate=True), max_tip=150)
    assert r.V_dt == pytest.approx((v[0.5], v[0.25]), rel=1e-12)
    assert abs(r.V / reference - 1) < 0.2 * abs(v[0.25] / reference - 1)


def test_a_slow_crack_near_the_lower_bound_runs_the_pair():
    """Near the lower bound (elasticity 15) one run's step error is beyond 1/2 V dt/d, so
    neither the skip for slow cracks nor one run in place of the pair is taken
    (docs/accuracy.md, "Where 1/2 V dt/d fails")."""
    p = RunParams(L=20, W=200, a0=30, eps0=0.35 * math.sqrt(2.4 / 20))  # near the bound
    acc = PRESETS["standard"].with_(window=None, steady_tol=None)
    V_ref = steady_for_G(p, p.G_over_G0).V
    for start in ("homogeneous", None):
        r = run_point(p, acc, max_tip=60, start=start)
        assert r.V_dt is not None and not r.step_limited
        coarse_error = r.V_dt[0] / V_ref - 1
        assert coarse_error > 0.5 * r.V_dt[0] * r.dt / p.d  # the old estimate's bound
        assert abs(r.V / V_ref - 1) <= acc.V_bound


# -- the Simulation owns its state; trackers between its chunks (trackers.py) ----------
from crackscope.lattice import rescale_strain  # noqa: E402
from crackscope.trackers import (Budget, Chunk, NonFinite, PathEnd, Stop, TipStops,  # noqa: E402
                                 Tracker)


def test_set_eps0_scales_the_running_field_and_the_params():
    """The live explorer's change of eps0: the whole field scales (the dynamics are linear
    in u), the broken bonds stay, the grips sit exactly at the new strain."""
    p = RunParams(L=10, W=120, a0=20, eps0=0.2)
    sim, twin = Simulation(p), Simulation(p)
    sim.advance(max_steps=800)
    twin.advance(max_steps=800)
    u0, breaks = sim.state.u.copy(), sim.breaks
    sim.set_eps0(0.25)
    assert sim.p == p.with_(eps0=0.25) and sim.breaks == breaks
    np.testing.assert_allclose(sim.state.u[:, 1:-1], 1.25 * u0[:, 1:-1], rtol=1e-13)
    np.testing.assert_array_equal(sim.state.u[:, -1], 0.25 * p.d * p.n)
    rescale_strain(twin.state, 0.25)  # the lattice's own rule, applied by hand
    np.testing.assert_array_equal(sim.state.u, twin.state.u)
    with pytest.raises(ValueError):
        sim.set_eps0(-1.0)  # refused before the lattice is touched
    assert sim.p.eps0 == 0.25


def test_drain_events_hands_each_event_out_once():
    p = RunParams(L=10, W=400, a0=20, eps0=0.25)
    sim = Simulation(p)
    sim.advance(max_steps=1500)
    first = sim.drain_events()
    assert len(first) > 0 and len(sim.events()) == 0 and len(sim.drain_events()) == 0
    sim.advance(max_steps=1500)
    later = sim.drain_events()
    assert len(later) > 0 and later[0, K.EV_T] > first[-1, K.EV_T]


@pytest.mark.parametrize("chunk", [7, 100, 10_000])
def test_an_arrest_stops_at_the_first_step_its_rule_holds_whatever_the_chunks(chunk):
    p = RunParams(L=8, W=60, a0=16, eps0=0.08)  # below the lower bound: the tip never moves
    sim = Simulation(p, dt_frac=0.9)
    stop = sim.run([TipStops(p)], chunk_steps=chunk)
    due = p.relaxation_time
    assert stop == Stop("arrested", "", sim.t) and due <= sim.t < due + sim.dt
    assert sim.steps == math.ceil(due / sim.dt - 1e-9)


def events(*rows):
    """Break events (t, kind, column, row, tip count)."""
    return np.array(rows, dtype=float).reshape(-1, K.EVENT_FIELDS)


class FakeSim:
    def __init__(self, p, t=0.0, tip=None):
        self.p, self.t = p, t
        self.tip_count = p.crack_cols if tip is None else tip
        self.x_tip = self.tip_count * p.d


def test_the_shatter_and_arrest_rules():
    p = RunParams(L=8, W=200, a0=16, eps0=0.2)
    m, c0 = p.crack_row, p.crack_cols
    stops = TipStops(p, stall_after=5.0)
    sim = FakeSim(p, t=1.0, tip=c0 + 1)
    assert stops.after(sim, Chunk(K.STOP_STEPS, events((1.0, 0, c0, m, c0 + 1)), 1)) is None
    assert stops.t_last_tip == 1.0 and stops.horizon(sim) == 1.0 + stops.arrest_after
    sim.t = 2.0  # a shear bond broke: the tip may now stay put for the stall time only
    assert stops.after(sim, Chunk(K.STOP_STEPS, events((2.0, 1, c0 - 3, m + 2, c0 + 1)), 1)) \
        is None
    assert stops.horizon(sim) == 1.0 + 5.0
    sim.t = 6.0
    got = stops.after(sim, Chunk(K.STOP_TIME, events(), 1))
    assert got.reason == "shattered" and got.idle == 5.0 and "1 bonds broke off" in got.message
    # a branch ahead of the window shatters at once; the off-line count past its limit too
    assert TipStops(p).after(sim, Chunk(K.STOP_AHEAD, events(), 1)).reason == "shattered"
    many = TipStops(p)
    rows = [(0.5, 1, c0 + i, m + 1, c0) for i in range(many.off_line.limit)]
    assert many.after(FakeSim(p, 0.5), Chunk(K.STOP_STEPS, events(*rows), 1)).reason == \
        "shattered"
    quiet = TipStops(p)
    assert quiet.after(FakeSim(p, quiet.arrest_after), Chunk(K.STOP_TIME, events(), 1)) == \
        Stop("arrested", "", quiet.arrest_after)


def test_budget_path_end_and_non_finite_stop_a_run():
    p = RunParams(L=8, W=60, a0=16, eps0=0.25)
    empty = Chunk(K.STOP_STEPS, events(), 1)
    assert NonFinite().after(FakeSim(p), Chunk(K.STOP_NONFINITE, events(), 1)).reason == \
        "non_finite"
    assert NonFinite().after(FakeSim(p), empty) is None
    sim = Simulation(p)
    assert sim.run([Budget(steps=500)], chunk_steps=64).reason == "limit"
    assert 500 <= sim.steps < 564
    clock = iter([0.0, 1.0, 3.0]).__next__
    assert Budget(wall_s=2.0, clock=clock).after(sim, empty) is None
    asked = []
    cancel = Budget(cancel=lambda: asked.append(1) or len(asked) > 1)
    assert cancel.after(sim, empty) is None and cancel.after(sim, empty).reason == "cancelled"
    sim = Simulation(p)
    stop = sim.run([PathEnd(p, windowed=False, max_tip=p.crack_cols + 3)], chunk_steps=10**6)
    assert stop.reason == "limit" and sim.tip_count == p.crack_cols + 3


def test_trackers_see_every_chunk_in_order_and_until_ends_a_call():
    seen = []

    class Log(Tracker):
        def __init__(self, name):
            self.name = name

        def after(self, sim, chunk):
            seen.append((self.name, chunk.steps))

    sim = Simulation(RunParams(L=8, W=60, a0=16, eps0=0.2))
    assert sim.run([Log("a"), Log("b")], chunk_steps=40, until=100) is None
    assert seen == [("a", 40), ("b", 40), ("a", 40), ("b", 40), ("a", 20), ("b", 20)]
    assert sim.steps == 100
