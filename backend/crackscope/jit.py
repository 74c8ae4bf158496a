"""The one place that sets numba's options for crackscope's kernels."""

from __future__ import annotations

import contextlib
import fcntl
import functools
import os
import time

# OpenMP threads that spin while they wait starve each other when the machine has
# more runnable threads than cores (a server with several live runs, a sweep
# beside the explorer): measured 4e7 bead-updates/s spinning against 7.5e8 with a
# short spin, under load.  Spin briefly, then sleep; set before numba loads OpenMP.
os.environ.setdefault("GOMP_SPINCOUNT", "1000")

import numba  # noqa: E402
from numba.core import caching, event  # noqa: E402

# Reassociation lets LLVM vectorise floating-point sums (the energy terms);
# no-NaN / no-inf flags stay off so that non-finite states are still detected.
FASTMATH = {"reassoc", "contract", "arcp", "nsz"}


def jit(parallel: bool = False, inline: str = "never", exact_order: bool = False):
    """njit with on-disk caching, GIL released, crackscope's fastmath set.

    ``exact_order`` drops reassociation: each bead's update is then evaluated
    as written whichever loop computes it, so the sweep's specialised loops
    agree bit for bit (the count of crossings needs no reordering to vectorise).
    """
    fastmath = FASTMATH - {"reassoc"} if exact_order else FASTMATH
    return numba.njit(cache=True, nogil=True, parallel=parallel, fastmath=fastmath,
                      inline=inline)


@contextlib.contextmanager
def _index_lock(cache_file: caching.IndexDataCacheFile, mode: int):
    os.makedirs(cache_file._cache_path, exist_ok=True)
    with open(cache_file._index_path + ".lock", "a") as lock:
        fcntl.flock(lock, mode)
        yield


def _under_index_lock(method, mode: int):
    @functools.wraps(method)
    def locked(self, *args):
        with _index_lock(self, mode):
            return method(self, *args)
    return locked


# numba writes a cache entry's index before its data and numbers data files by the
# index it read, so processes compiling at once (a worker pool's first points, a test
# suite's subprocesses) can leave an index pointing at another signature's machine
# code, and every later load of it crashes (numba issue 4807).  Saving and loading
# under one file lock per index makes each entry whole before anyone reads it.
if not hasattr(caching.IndexDataCacheFile.save, "__wrapped__"):  # a re-import must not nest
    caching.IndexDataCacheFile.save = _under_index_lock(caching.IndexDataCacheFile.save,
                                                        fcntl.LOCK_EX)
    caching.IndexDataCacheFile.load = _under_index_lock(caching.IndexDataCacheFile.load,
                                                        fcntl.LOCK_SH)


class _CompileReport(event.Listener):
    """Tells ``say`` of each kernel numba compiles (not those it loads from its disk cache):
    its name and its arrays' dtypes when it starts (the kernels it calls, compiled within
    it, indented), its seconds when done."""

    def __init__(self, say):
        self.say, self.depth, self.started, self.count = say, 0, [], 0

    def on_start(self, ev):
        self.depth += 1
        self.started.append(time.perf_counter())
        d = ev.data
        kinds = sorted({str(getattr(a, "dtype", "")) for a in d["args"]} - {""})
        what = f"{d['dispatcher'].py_func.__name__} ({', '.join(kinds) or '-'})"
        self.say(f"compiling {what}" if self.depth == 1 else f"{'  ' * self.depth}and {what}")

    def on_end(self, ev):
        self.depth -= 1
        took = time.perf_counter() - self.started.pop()
        if self.depth == 0:
            self.count += 1
            self.say(f"  compiled in {took:.1f} s")


@contextlib.contextmanager
def reporting_compiles(say):
    """Within it, every kernel compile is told to ``say`` (a callable taking a line);
    yields the report, whose ``count`` is the number of kernels compiled."""
    report = _CompileReport(say)
    with event.install_listener("numba:compile", report):
        yield report
