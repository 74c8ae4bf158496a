"""The kernels' thread count leaves the result unchanged: each column's update is
independent of how the columns are split between threads, and the crossing search
is serial."""

from __future__ import annotations

import numpy as np
from numba import get_num_threads, set_num_threads

from crackscope import kernels as K
from crackscope.params import RunParams
from crackscope.stepper import Simulation


def test_small_lattice_runs_on_one_thread():
    assert K.threads_for_beads(K.PARALLEL_MIN_BEADS - 1) == 1
    assert K.threads_for_beads(K.PARALLEL_MIN_BEADS) == get_num_threads()


def test_result_does_not_depend_on_the_thread_count():
    p = RunParams(L=40, W=1200, a0=300, eps0=0.3)
    assert p.beads >= K.PARALLEL_MIN_BEADS
    runs = []
    before = get_num_threads()
    for threads in (1, 2):
        set_num_threads(min(threads, before))
        try:
            sim = Simulation(p)
            sim.advance(max_steps=400)
            assert sim.threads == min(threads, before)
        finally:
            set_num_threads(before)
        runs.append((sim.state.u.copy(), sim.events()))
    (u1, ev1), (u2, ev2) = runs
    assert len(ev1) > 5  # the crack ran
    np.testing.assert_array_equal(u1, u2)
    np.testing.assert_array_equal(ev1, ev2)
