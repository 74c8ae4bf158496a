"""The kernels' thread count leaves the result unchanged: each column's update is
independent of how the columns are split between threads, and the crossing search
is serial."""

from __future__ import annotations

import numpy as np
import pytest
from numba import get_num_threads, set_num_threads

from crackscope import kernels as K
from crackscope.params import RunParams
from crackscope.stepper import Simulation
from crackscope.threads import PROBE_ORDER, PROBE_EVERY_S, SLOT_S, ThreadPicker, ladder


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
            sim = Simulation(p, pick_threads=False)
            sim.advance(max_steps=400)
            assert sim.threads == min(threads, before)
        finally:
            set_num_threads(before)
        runs.append((sim.state.u.copy(), sim.events()))
    (u1, ev1), (u2, ev2) = runs
    assert len(ev1) > 5  # the crack ran
    np.testing.assert_array_equal(u1, u2)
    np.testing.assert_array_equal(ev1, ev2)


def test_the_ladder_of_counts():
    assert ladder(1) == [1]
    assert ladder(2) == [1, 2]
    assert ladder(6) == [1, 2, 4, 6]


def feed(picker: ThreadPicker, rate: dict, seconds: float) -> None:
    """Calls of ``SLOT_S / 2`` each, at the bead-updates per second ``rate`` gives
    the count the picker asks for, for ``seconds`` in all."""
    for _ in range(int(seconds / (SLOT_S / 2))):
        n = picker.threads
        picker.record(n, 10, rate[n] * SLOT_S / 2, SLOT_S / 2)


def test_the_picker_takes_the_faster_count_and_tries_again():
    picker = ThreadPicker(10**6, most=2)
    assert picker.threads == 2  # before any measurement: all of them
    feed(picker, {1: 2e9, 2: 1e9}, len(PROBE_ORDER) * SLOT_S * 1.5)
    assert picker.probes == 1 and picker.threads == 1
    # the machine frees up: the next probe goes back to two threads
    feed(picker, {1: 1e9, 2: 1.8e9}, PROBE_EVERY_S + len(PROBE_ORDER) * SLOT_S * 1.5)
    assert picker.probes == 2 and picker.threads == 2
    assert picker.most_used in (1, 2) and picker.steps_on_fewer > 0


def test_the_picker_keeps_its_count_within_the_margin():
    picker = ThreadPicker(10**6, most=2)
    feed(picker, {1: 1.05e9, 2: 1e9}, len(PROBE_ORDER) * SLOT_S * 1.5)
    assert picker.probes == 1 and picker.threads == 2


def test_small_lattices_and_a_fixed_count_are_not_probed():
    small = ThreadPicker(K.PARALLEL_MIN_BEADS - 1, most=2)
    fixed = ThreadPicker(10**6, most=2, pick=False)
    for picker in (small, fixed):
        feed(picker, {1: 2e9, 2: 1e9}, 1.0)
        assert picker.probes == 0
    assert small.threads == 1 and fixed.threads == 2


def test_a_probe_slot_is_short_whatever_the_caller_asks():
    """During a probe a call takes the steps of about one slot at the count's last rate;
    between probes the caller's chunk is untouched."""
    beads, rate = 10**6, {1: 1e9, 2: 2e9}
    picker = ThreadPicker(beads, most=2)
    assert picker.slot_steps(beads) is None  # nothing measured yet
    feed(picker, rate, SLOT_S)
    n = picker.threads
    assert picker.slot_steps(beads) == int(SLOT_S * rate[n] / beads)
    feed(picker, rate, len(PROBE_ORDER) * SLOT_S * 1.5)
    assert picker.probes == 1 and picker.slot_steps(beads) is None


def test_a_run_probes_in_short_slots():
    """Long calls on a big lattice: the steps on one thread are those of the probes'
    slots (about SLOT_S each), not whole calls."""
    p = RunParams(L=400, W=1600, a0=200, eps0=0.2)
    sim = Simulation(p, pick_threads=True)
    if len(sim._threads.ladder) < 2:
        pytest.skip("one core: no thread counts to probe")
    for _ in range(2):  # the first call's rate is not recorded (it may load the kernels)
        sim.advance(max_steps=2000)
    picker, beads = sim._threads, sim.state.buf[0].size
    # calls far longer than a slot on this machine, however fast it steps
    call = max(2000, int(200 * SLOT_S * max(picker._rate.values()) / beads))
    for _ in range(2):
        sim.advance(max_steps=call)
    assert sim.steps > 4000 + call  # (the crack may reach the strip's end in the last call)
    one_thread_slots = PROBE_ORDER.count(-1) * (picker.probes + 1)
    most_per_slot = 4 * SLOT_S * max(picker._rate.values()) / beads + 1
    assert 0 < picker.steps_on[1] <= one_thread_slots * most_per_slot < call
