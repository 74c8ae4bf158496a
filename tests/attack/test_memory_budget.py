"""Attack: a strip that passes the bead cap but whose moving window allocates gigabytes.

The estimate (crackscope.footprint) is checked against what a Simulation really holds,
and an oversize strip is refused before anything is allocated: 422 naming the field on
REST, exit 2 on the CLI, with the estimate in the message."""

from __future__ import annotations

import subprocess
import time

import httpx
import numpy as np
import pytest
from attackhelpers import PYTHON, REPO, rss_mb, running

from crackscope.accuracy import get_accuracy
from crackscope.footprint import RunRefused, run_bytes
from crackscope.params import RunParams
from crackscope.run import preflight, run_point
from crackscope.stepper import Effects, Simulation, Window

#: the issue's strip: 5.6e6 beads (under the 6e6 cap) but a 19000-column window at precise
OVERSIZE = {"L": 4000, "W": 1400, "a0": 10}
GiB = 2**30


@pytest.mark.parametrize("window,effects,dtype", [
    (None, Effects(), np.float64),
    (Window(), Effects(), np.float64),
    (Window(1.0, 0.5), Effects(), np.float32),
    (Window(), Effects(mass=4.0, disorder_width=0.2), np.float64),
])
def test_estimate_covers_what_a_simulation_holds(window, effects, dtype):
    p = RunParams(L=40, W=300, a0=60)
    sim = Simulation(p, dtype=dtype, effects=effects, window=window)
    s = sim.state
    held = sum(a.nbytes for a in (s.buf, s.vbuf, s.ws, s.wh, s.ths, s.thh, s.flags))
    est = run_bytes(p, dtype=dtype, effects=effects, window=window)
    assert est["state"] == held  # the same shapes: the estimate cannot drift
    assert est["total"] >= held + sim._ev.nbytes


def test_issue_strip_estimate_is_gigabytes():
    acc = get_accuracy("precise")
    est = run_bytes(RunParams(**OVERSIZE), dtype=acc.np_dtype, effects=Effects(),
                    window=acc.window)
    assert est["columns"] == 19000 and est["rows"] == 4001
    assert 2.0 * GiB < est["total"] < 3.0 * GiB  # 26 bytes a bead (float64 state, 1-byte masks)
    # the preset's steady start solves its field on the window too: 56 bytes a bead more
    steady = run_bytes(RunParams(**OVERSIZE), dtype=acc.np_dtype, effects=Effects(),
                       window=acc.window, start="steady")
    assert steady["columns"] == 19000 and 5.0 * GiB < steady["total"] < 7.0 * GiB
    with pytest.raises(RunRefused, match=r"5\.\d\d GiB.*19000 columns x 4001 rows"):
        preflight(RunParams(**OVERSIZE), "precise", memory_budget=2 * GiB)
    with pytest.raises(RunRefused, match=r"2\.\d\d GiB.*19000 columns x 4001 rows"):
        preflight(RunParams(**OVERSIZE), "precise", memory_budget=2 * GiB, start="homogeneous")


@pytest.mark.parametrize("start", ["steady", "relaxed"])
def test_a_start_in_place_is_counted_with_the_columns_it_allocates(start):
    """The window of a steady or relaxed start begins around the tip: fewer columns than
    the homogeneous start's (which holds the whole initial crack), plus its field."""
    import tracemalloc

    p, window = RunParams(L=40, W=600, a0=200), Window()
    tracemalloc.start()
    sim = Simulation(p, window=window, start=start)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    est = run_bytes(p, dtype=np.float64, effects=Effects(), window=window, start=start)
    paper = run_bytes(p, dtype=np.float64, effects=Effects(), window=window)
    assert est["columns"] == sim.state.nc < paper["columns"]
    s = sim.state
    assert est["state"] == sum(a.nbytes for a in (s.buf, s.vbuf, s.ws, s.wh, s.ths, s.thh,
                                                     s.flags))
    assert est["start"] > 0 and paper["start"] == 0
    assert est["total"] >= peak  # numpy's allocations (the compiled parts' are not traced)


def test_engine_refuses_before_allocating():
    import tracemalloc

    tracemalloc.start()
    with pytest.raises(RunRefused) as exc:
        run_point(RunParams(**OVERSIZE), "precise", memory_budget=2 * GiB)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert exc.value.field == "L"
    assert peak < 50 * 2**20, f"{peak / 2**20:.0f} MiB allocated before the refusal"


def test_cli_refuses_with_exit_2_and_the_estimate():
    t0 = time.monotonic()
    r = subprocess.run([PYTHON, "-m", "crackscope.cli", "run", "--L", "4000", "--W", "1400",
                        "--a0", "10", "--accuracy", "precise"], cwd=REPO, capture_output=True,
                       text=True, timeout=120,
                       env={"PYTHONPATH": str(REPO / "backend"),
                            "CRACKSCOPE_MEMORY_BUDGET": str(2 * GiB), "PATH": "/usr/bin:/bin"})
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "GiB" in lines[0] and "--L" in lines[0], r.stderr
    assert time.monotonic() - t0 < 60


def test_rest_refuses_with_422_before_allocating(tmp_path):
    spec = {"base": OVERSIZE, "param": "eps0", "values": [0.2], "accuracy": "precise"}
    with running(tmp_path, {"CRACKSCOPE_MEMORY_BUDGET": str(2 * GiB)}) as srv:
        before = rss_mb(srv.proc.pid)
        r = httpx.post(srv.url + "/api/jobs", json=spec, timeout=30)
        after = rss_mb(srv.proc.pid)
    assert r.status_code == 422, r.text
    d = r.json()["detail"][0]
    assert d["loc"] == ["body", "base", "L"]
    assert "GiB" in d["msg"] and "memory budget of 2.00 GiB" in d["msg"]
    assert after - before < 100, f"server grew {after - before:.0f} MiB"
