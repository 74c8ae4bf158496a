"""``run`` and ``bench`` on the same point, with and without a competing CPU hog.

    python benchmarks/bench_load.py [--eps0 0.2] [--L 200] [--W 1600] [--hogs 1] [--repeat 1]

For each load (none, then ``--hogs`` processes spinning in a Python loop) and each
thread policy (``CRACKSCOPE_ADAPTIVE_THREADS`` on: the run picks its thread count by
measurement; off: all of numba's threads), a fresh process runs

* *run*: ``run_point`` at the point, one run of the ``standard`` step (no Richardson
  pair), its steps and bead-updates counted;
* *bench*: ``kernels.sweep_loop`` (the figure ``crackscope bench`` prints), the same
  steps on the same lattice (the run's moving window), all of numba's threads;

and the table gives bead-updates per wall second of both, their ratio, and the
threads the run ended on.  Kernels load from numba's disk cache (run ``crackscope
bench`` once first).  The machine's other load is printed with each row: on a shared
machine it is part of every figure.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

CHILD = r"""
import json, sys, time
from crackscope import kernels as K
from crackscope.accuracy import get_accuracy
from crackscope.bench import _coef
from crackscope.footprint import state_columns
from crackscope.lattice import initial_state
from crackscope.params import RunParams
from crackscope.run import run_point

p = RunParams(**json.loads(sys.argv[1]))
acc = get_accuracy("standard").with_(extrapolate=False)
t0 = time.perf_counter()
r = run_point(p, acc, profile=True)
run_wall = time.perf_counter() - t0
s = initial_state(p, columns=state_columns(p, acc.window))
args = (s.buf, s.vbuf, s.ws, s.wh, s.ths, s.thh, _coef(s.buf.dtype), p.crack_row, s.flags)
K.sweep_loop(*args, 2, True)
t0 = time.perf_counter()
K.sweep_loop(*args, r.steps, True)
bench_wall = time.perf_counter() - t0
print(json.dumps({"steps": r.steps, "work": r.profile["bead_updates"], "run_s": run_wall,
                  "bench_s": bench_wall, "threads": r.profile["threads"], "V": r.V}))
"""

HOG = "while True: pass"


def measure(params: dict, adaptive: bool) -> dict:
    env = dict(os.environ, CRACKSCOPE_ADAPTIVE_THREADS="1" if adaptive else "0")
    out = subprocess.run([sys.executable, "-c", CHILD, json.dumps(params)], env=env,
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--eps0", type=float, default=0.2)
    ap.add_argument("--L", type=float, default=200.0)
    ap.add_argument("--W", type=float, default=1600.0)
    ap.add_argument("--hogs", type=int, default=1)
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args()
    params = {"eps0": a.eps0, "L": a.L, "W": a.W, "a0": a.W / 4}
    print(f"point {params}, standard step (one run); bead-updates per wall second")
    print(f"{'load':<8} {'threads':<9} {'run':>9} {'bench':>9} {'run/bench':>9} "
          f"{'run s':>7} {'steps':>6} {'ended on':>8}  load average")
    for hogs in (0, a.hogs):
        procs = [subprocess.Popen([sys.executable, "-c", HOG]) for _ in range(hogs)]
        try:
            time.sleep(0.5 if hogs else 0.0)
            for adaptive in (False, True):
                for _ in range(a.repeat):
                    m = measure(params, adaptive)
                    run, bench = m["work"] / m["run_s"], m["work"] / m["bench_s"]
                    print(f"{f'{hogs} hog' + ('s' if hogs != 1 else ''):<8} "
                          f"{'adaptive' if adaptive else 'all':<9} {run:9.3g} {bench:9.3g} "
                          f"{run / bench:9.2f} {m['run_s']:7.2f} {m['steps']:6d} "
                          f"{m['threads']:8d}  {os.getloadavg()[0]:.1f}", flush=True)
        finally:
            for proc in procs:
                proc.kill()
                proc.wait()


if __name__ == "__main__":
    main()
