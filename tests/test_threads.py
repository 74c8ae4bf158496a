"""The kernels' thread count: chosen by measurement (``kernels.ThreadChoice``), and
without effect on the result (each column's update is independent of the split)."""

from __future__ import annotations

import numpy as np

from crackscope import kernels as K
from crackscope.params import RunParams
from crackscope.stepper import Simulation

BIG = 10 * K.PARALLEL_MIN_BEADS


def drive(choice: K.ThreadChoice, ticks_per_bead: dict, calls: int) -> list[int]:
    """Calls of ``calls`` steps each, every count costing its ticks per bead-update."""
    used = []
    for _ in range(calls):
        n = choice.next()
        used.append(n)
        choice.record(ticks_per_bead[n] * 10 * choice.beads, 10)
    return used


def test_small_lattice_runs_on_one_thread():
    choice = K.ThreadChoice(K.PARALLEL_MIN_BEADS - 1)
    assert choice.counts == [1] and not choice.adaptive
    assert {choice.next() for _ in range(40)} == {1}


def test_moves_to_the_faster_count_and_back(monkeypatch):
    monkeypatch.setattr(K, "get_num_threads", lambda: 4)
    choice = K.ThreadChoice(BIG)
    assert choice.counts == [1, 2, 4] and choice.current == 4
    # four threads slowed by other load: two are faster, one is slower still
    used = drive(choice, {4: 3.0, 2: 1.0, 1: 2.0}, 5 * K.ThreadChoice.PROBE_EVERY)
    assert choice.current == 2
    assert used.count(2) > 3 * K.ThreadChoice.PROBE_EVERY  # the probes are few
    # the load goes away: four threads are the fastest again
    drive(choice, {4: 0.5, 2: 1.0, 1: 2.0}, 12 * K.ThreadChoice.PROBE_EVERY)
    assert choice.current == 4


def test_fixed_policy_keeps_all_threads(monkeypatch):
    monkeypatch.setattr(K, "get_num_threads", lambda: 2)
    choice = K.ThreadChoice(BIG, adaptive=False)
    assert set(drive(choice, {2: 9.0, 1: 1.0}, 3 * K.ThreadChoice.PROBE_EVERY)) == {2}


def test_result_does_not_depend_on_the_thread_count():
    p = RunParams(L=40, W=1200, a0=300, eps0=0.3)
    assert p.beads >= K.PARALLEL_MIN_BEADS
    runs = []
    for threads in (1, 2):
        sim = Simulation(p)
        sim._threads.adaptive, sim._threads.current = False, threads
        sim.advance(max_steps=400)
        assert sim.threads == threads
        runs.append((sim.state.u.copy(), sim.events()))
    (u1, ev1), (u2, ev2) = runs
    assert len(ev1) > 5  # the crack ran
    np.testing.assert_array_equal(u1, u2)
    np.testing.assert_array_equal(ev1, ev2)
