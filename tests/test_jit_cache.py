"""numba's disk cache stays whole when several processes compile at once."""

import fcntl
import os
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import pytest
from numba.core import caching

import crackscope.jit  # noqa: F401  (installs the cache lock)

BACKEND = str(Path(__file__).parents[1] / "backend")


def test_a_cache_entry_is_not_saved_while_its_index_is_locked(tmp_path):
    cache = caching.IndexDataCacheFile(str(tmp_path), "probe", source_stamp=(1.0, 1))
    saved = threading.Event()
    with open(cache._index_path + ".lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_SH)  # a reader is loading
        writer = threading.Thread(target=lambda: (cache.save("key", b"code"), saved.set()))
        writer.start()
        time.sleep(0.3)
        assert not saved.is_set()
    writer.join(timeout=10)
    assert saved.is_set() and cache.load("key") == b"code"


KERNEL = textwrap.dedent("""
    import sys
    import crackscope.jit
    import numba
    import numpy as np

    @numba.njit(cache=True)
    def scaled(a, s):
        return a * s + 1

    which = sys.argv[1]
    value = {"i": np.int64(3), "f": np.float64(3.0), "c": np.complex128(3.0),
             "u": np.uint8(3), "g": np.float32(3.0), "h": np.int16(3)}[which]
    start = float(sys.argv[2])
    import time
    while time.time() < start:
        pass
    assert scaled(np.arange(4).astype(type(value)), value)[2] == type(value)(7)
""")


@pytest.mark.slow
def test_processes_compiling_different_signatures_at_once_leave_a_loadable_cache(tmp_path):
    (tmp_path / "cached_probe.py").write_text(KERNEL)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), BACKEND]),
           "NUMBA_CACHE_DIR": str(tmp_path / "cache")}
    run = [sys.executable, str(tmp_path / "cached_probe.py")]
    for attempt in range(2):  # first round compiles at once; second loads what was saved
        start = time.time() + 4
        procs = [subprocess.Popen([*run, which, str(start)], env=env) for which in "ifcugh"]
        assert [p.wait(timeout=120) for p in procs] == [0] * 6, f"round {attempt}"
