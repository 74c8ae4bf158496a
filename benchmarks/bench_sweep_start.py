"""How soon a ``crackscope sweep`` computes its first point, against a plain process pool.

    python benchmarks/bench_sweep_start.py [--eps0 0.05:0.34:12] [--accuracy quick] [--repeat 1]

Runs, in turn, ``--repeat`` times:

* *sweep*: ``crackscope sweep --eps0 ... --accuracy ... --workers 2`` as a process, on a
  fresh store; from the store, when its first point began (its ``computed_at`` less its
  ``wall_s``) and its last ended, both counted from the process's start;
* *plain pool*: a process with a ``ProcessPoolExecutor`` (forkserver, two workers, one
  kernel thread each) that imports ``run_point`` in each worker and runs the same points.

Each row gives the process's wall seconds, the first point's start, and the sum of the
points' own ``wall_s``.  The machine's load average is printed with each row.
"""

from __future__ import annotations

import argparse
import json
import os
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PLAIN = r"""
import json, sys, time
t_start = float(sys.argv[3])
import concurrent.futures as cf, multiprocessing as mp

def init():
    import numba
    numba.set_num_threads(1)

def point(eps0, accuracy):
    from crackscope.params import RunParams
    from crackscope.run import run_point
    t = time.time()
    r = run_point(RunParams(eps0=eps0), accuracy)
    return t, r.wall_s

if __name__ == "__main__":
    values, accuracy = json.loads(sys.argv[1]), sys.argv[2]
    with cf.ProcessPoolExecutor(2, mp_context=mp.get_context("forkserver"),
                                initializer=init) as pool:
        out = list(pool.map(point, values, [accuracy] * len(values)))
    print(json.dumps({"first": min(t for t, _ in out) - t_start,
                      "points_s": sum(w for _, w in out)}))
"""


def values_of(text: str) -> list[float]:
    start, stop, num = text.split(":")
    n = int(num)
    return [float(start) + (float(stop) - float(start)) * i / (n - 1) for i in range(n)]


def sweep(eps0: str, accuracy: str, tmp: Path) -> dict:
    db, out = tmp / f"s{time.time_ns()}.db", tmp / f"o{time.time_ns()}"
    t0 = time.time()
    subprocess.run([sys.executable, "-m", "crackscope.cli", "sweep", "--eps0", eps0,
                    "--accuracy", accuracy, "--workers", "2", "--db", str(db), "--out", str(out),
                    "--quiet", "--no-progress"], check=True, capture_output=True, text=True)
    wall = time.time() - t0
    with sqlite3.connect(db) as c:
        rows = [(at, json.loads(res)["wall_s"]) for at, res in
                c.execute("SELECT computed_at, result FROM points WHERE result IS NOT NULL")]
    return {"process_s": wall, "first": min(at - w for at, w in rows) - t0,
            "points_s": sum(w for _, w in rows)}


def plain(eps0: str, accuracy: str, tmp: Path) -> dict:
    script = tmp / "plain_pool.py"
    script.write_text(PLAIN)
    t0 = time.time()
    out = subprocess.run([sys.executable, str(script), json.dumps(values_of(eps0)), accuracy,
                          repr(t0)], check=True, capture_output=True, text=True)
    return {"process_s": time.time() - t0, **json.loads(out.stdout)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--eps0", default="0.05:0.34:12")
    ap.add_argument("--accuracy", default="quick")
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args()
    print(f"{a.eps0} ({a.accuracy}), 2 workers; seconds from the process's start")
    print(f"{'':<11} {'process':>7} {'1st point':>9} {'points':>7}  load avg")
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(a.repeat):
            for name, fn in (("sweep", sweep), ("plain pool", plain)):
                m = fn(a.eps0, a.accuracy, Path(tmp))
                print(f"{name:<11} {m['process_s']:7.2f} {m['first']:9.2f} {m['points_s']:7.2f}"
                      f"  {os.getloadavg()[0]:.1f}", flush=True)


if __name__ == "__main__":
    main()
