"""How many threads a run's kernels use: chosen by measuring them while it runs.

Every step is a parallel region, and its threads meet at a barrier at the end of
the sweep.  On a machine with more runnable threads than cores (other processes,
a sweep beside the explorer) one of them is often descheduled, and the others
wait for it at every step: two threads can then step slower than one.  The
result does not depend on the thread count (tests/test_threads.py), so a
``ThreadPicker`` tries the counts in turn, a short slot of stepping each (a call in a
probe is cut to a slot's steps), keeps
the faster, and tries again every ``PROBE_EVERY_S`` of stepping
(``CRACKSCOPE_PICK_THREADS=0`` keeps numba's count).
"""

from __future__ import annotations

from contextlib import contextmanager

from . import kernels as K
from .kernels import get_num_threads, set_num_threads
#: wall seconds of stepping each thread count gets in a probe (one call at least)
SLOT_S = 0.03
#: a probe's slots, as a ladder step from the current count (0: the current)
PROBE_ORDER = (0, -1, 0, -1, 0, +1, 0, +1)
#: wall seconds of stepping between two probes
PROBE_EVERY_S = 1.5
#: a count other than the current one must step this much faster to be taken
MARGIN = 1.1


def ladder(most: int) -> list[int]:
    """The thread counts tried: 1, 2, 4, ... up to ``most`` (``most`` included)."""
    counts, n = [], 1
    while n < most:
        counts.append(n)
        n *= 2
    return counts + [most]


class ThreadPicker:
    """The thread count of the next call of the compiled loop, and what the calls
    measured: ``threads`` before a call, ``record(threads, work, seconds)`` after it.

    ``pick=False`` keeps ``most`` threads (numba's count for the calling thread)."""

    def __init__(self, beads: int, *, most: int | None = None, pick: bool = True):
        most = get_num_threads() if most is None else most
        self.ladder = ladder(most if beads >= K.PARALLEL_MIN_BEADS else 1)
        self.pick = pick and len(self.ladder) > 1
        self._at = len(self.ladder) - 1  # the current count's place on the ladder
        self._work = {n: 0.0 for n in self.ladder}     # of the probe under way
        self._seconds = {n: 0.0 for n in self.ladder}
        self._slot, self._slot_s = 0, 0.0
        self._since_probe = PROBE_EVERY_S  # the first calls are a probe
        self.steps_on = {n: 0 for n in self.ladder}    # steps taken on each count
        self._rate = {}  # bead-updates per second of each count's last call
        self.probes = 0
        self.calls = 0

    @property
    def threads(self) -> int:
        if not self.probing:
            return self.ladder[self._at]
        return self.ladder[self._probed_at(self._slot)]

    @property
    def probing(self) -> bool:
        """Whether the next call is a slot of a probe."""
        return self.pick and self._since_probe >= PROBE_EVERY_S

    @property
    def most_used(self) -> int:
        """The count that took most of the steps so far."""
        return max(self.steps_on, key=lambda n: (self.steps_on[n], n))

    @property
    def steps_on_fewer(self) -> int:
        """Steps taken on fewer threads than the most."""
        return sum(k for n, k in self.steps_on.items() if n < self.ladder[-1])

    def slot_steps(self, beads: int) -> int | None:
        """The most steps the next call may take: during a probe, those that fill about one
        slot at the count's last measured rate (a caller's long call would otherwise make
        the slot as long); None outside a probe."""
        if not self.probing or not self._rate:
            return None
        rate = self._rate.get(self.threads, max(self._rate.values()))
        return max(1, int(SLOT_S * rate / beads))

    def _probed_at(self, slot: int) -> int:
        return min(max(self._at + PROBE_ORDER[slot], 0), len(self.ladder) - 1)

    def record(self, threads: int, steps: int, work: float, seconds: float) -> None:
        """One call of the compiled loop: ``steps`` steps, ``work`` bead-updates in
        ``seconds`` of wall time on ``threads`` threads."""
        self.steps_on[threads] = self.steps_on.get(threads, 0) + steps
        self.calls += 1
        if not self.pick or self.calls == 1:
            return  # in a fresh process the first call also loads the kernels
        if seconds > 0:
            self._rate[threads] = work / seconds
        if not self.probing:
            self._since_probe += seconds
            return
        self._work[threads] += work
        self._seconds[threads] += seconds
        self._slot_s += seconds
        if self._slot_s < SLOT_S:
            return
        self._slot, self._slot_s = self._slot + 1, 0.0
        if self._slot == len(PROBE_ORDER):
            self._choose()

    def _choose(self) -> None:
        rate = {n: self._work[n] / self._seconds[n] for n in self.ladder if self._seconds[n] > 0}
        current = self.ladder[self._at]
        best = max(rate, key=rate.get)
        if best != current and rate[best] > MARGIN * rate[current]:
            self._at = self.ladder.index(best)
        self.probes += 1
        self._slot, self._since_probe = 0, 0.0
        self._work = dict.fromkeys(self.ladder, 0.0)
        self._seconds = dict.fromkeys(self.ladder, 0.0)


@contextmanager
def running_on(threads: int):
    """Run the kernels called inside on ``threads`` threads (numba's count is per
    calling thread, set from Python: a compiled function that sets it cannot be
    cached)."""
    before = get_num_threads()
    if threads == before:
        yield
        return
    set_num_threads(threads)
    try:
        yield
    finally:
        set_num_threads(before)
