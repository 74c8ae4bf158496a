"""Job store benchmark (not a test): what a submit, a resubmit and a client's list cost as
the store fills with other clients' jobs.

Builds a real SQLite store with ``--jobs`` ended jobs of 50 points (from ``--owners``
owners), then times, for one more client: the first submit of a ``--points``-point sweep
(its points expanded and checked), its resubmits (found by the spec's hash), and
``GET /api/jobs?limit=20``'s query of its own jobs.  The runner is not started: nothing
is computed.  The last line is the machine's 1-minute load average.

    .venv/bin/python benchmarks/bench_job_store.py [--jobs 2000] [--owners 50] [--points 200]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

from crackscope.sweeps.executors import LocalPoolExecutor
from crackscope.sweeps.jobs import JobRunner
from crackscope.sweeps.spec import SweepSpec
from crackscope.sweeps.store import Store

TINY = {"L": 20, "W": 80, "a0": 20}


def spec(n: int, shift: float = 0.0) -> SweepSpec:
    return SweepSpec(base=TINY, param="eps0", accuracy="preview",
                     values=[0.36 + 1e-4 * k + shift for k in range(n)])


def ms(f, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(1000 * (time.perf_counter() - t0))
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2000)
    ap.add_argument("--owners", type=int, default=50)
    ap.add_argument("--points", type=int, default=200)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        store = Store(os.path.join(tmp, "jobs.db"))
        runner = JobRunner(store, LocalPoolExecutor(1), max_points_per_job=args.points)
        for i in range(args.jobs):
            job, _ = runner.submit(spec(50, 0.01 + 1e-7 * i), owner=f"owner{i % args.owners}")
            store.set_status(job["id"], "cancelled")
        big = spec(args.points)
        first = ms(lambda: runner.submit(big, owner="me"), 1)
        again = ms(lambda: runner.submit(big, owner="me"), 20)
        listed = ms(lambda: store.jobs(0, 20, None, "me"), 20)
        print(f"store of {args.jobs} jobs x 50 points ({args.owners} owners):")
        print(f"  first submit of {args.points} points  {first:8.2f} ms")
        print(f"  resubmit (by spec hash)       {again:8.2f} ms (median of 20)")
        print(f"  a client's list, limit 20     {listed:8.2f} ms (median of 20)")
        print(f"  load average (1 min)          {os.getloadavg()[0]:8.1f}")
        store.close()


if __name__ == "__main__":
    main()
