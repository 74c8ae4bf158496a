"""``run`` and ``bench`` on the same point, with and without a competing CPU hog.

    python benchmarks/bench_load.py [--eps0 0.2] [--L 200] [--W 1600] [--hogs 1] [--repeat 1]

For each load (none, then ``--hogs`` processes spinning in a Python loop) a fresh
process runs

* the interpreter start and imports, and the kernels' load from numba's disk cache;
* *run*: ``run_point`` at the point, one run of the ``standard`` step (no Richardson
  pair), twice: the first pays for what a process does once (the start field), the
  second is the run alone;
* *bench*: ``kernels.sweep_loop`` (the figure ``crackscope bench`` prints), the
  run's steps on the same lattice (its moving window), all of numba's threads;

and the table gives the wall seconds of each part (*process*: everything but the
bench, as a ``crackscope run`` command would take), the bead-updates per wall second
of the repeated run and of the bench, their ratio, and the threads the run ran on.  Kernels load from numba's disk cache (run ``crackscope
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
spawned = float(sys.argv[2])
t0 = time.time()
from crackscope import kernels as K
from crackscope.accuracy import get_accuracy
from crackscope.bench import _coef, warm_up_seconds
from crackscope.footprint import state_columns
from crackscope.lattice import initial_state
from crackscope.params import RunParams
from crackscope.run import run_point

out = {"start_s": t0 - spawned, "import_s": time.time() - t0, "load_s": warm_up_seconds()}
p = RunParams(**json.loads(sys.argv[1]))
acc = get_accuracy("standard").with_(extrapolate=False)
for name in ("first", "again"):
    t1 = time.perf_counter()
    r = run_point(p, acc, profile=True)
    out[f"{name}_s"] = time.perf_counter() - t1
    out[f"{name}_compiled_s"] = r.profile["compiled_s"]
s = initial_state(p, columns=state_columns(p, acc.window))
args = (s.buf, s.vbuf, s.ws, s.wh, s.ths, s.thh, _coef(s.buf.dtype), p.crack_row, s.flags)
K.sweep_loop(*args, 2, True)
t1 = time.perf_counter()
K.sweep_loop(*args, r.steps, True)
out["bench_s"] = time.perf_counter() - t1
out.update(steps=r.steps, work=r.profile["bead_updates"], threads=r.profile["threads"])
out["process_s"] = time.time() - spawned - out["bench_s"]
print(json.dumps(out))
"""

HOG = "while True: pass"


def measure(params: dict) -> dict:
    out = subprocess.run([sys.executable, "-c", CHILD, json.dumps(params), repr(time.time())],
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
    print(f"point {params}, standard step (one run); wall seconds, and bead-updates per "
          "wall second of the run repeated in the process and of the kernel (bench)")
    print(f"{'load':<7} {'process':>7} {'imports':>7} {'kernels':>7} "
          f"{'1st run':>7} {'again':>6} {'bench':>6} {'again/s':>8} {'bench/s':>8} "
          f"{'ratio':>5} {'thr':>3}  load avg")
    for hogs in (0, a.hogs):
        procs = [subprocess.Popen([sys.executable, "-c", HOG]) for _ in range(hogs)]
        try:
            time.sleep(0.5 if hogs else 0.0)
            for _ in range(a.repeat):
                m = measure(params)
                again, bench = m["work"] / m["again_s"], m["work"] / m["bench_s"]
                load = f"{hogs} hog" + ("s" if hogs != 1 else "")
                print(f"{load:<7} {m['process_s']:7.2f} {m['import_s'] + m['start_s']:7.2f} "
                      f"{m['load_s']:7.2f} {m['first_s']:7.2f} {m['again_s']:6.2f} "
                      f"{m['bench_s']:6.2f} {again:8.3g} {bench:8.3g} {again / bench:5.2f} "
                      f"{m['threads']:3d}  {os.getloadavg()[0]:.1f}", flush=True)
        finally:
            for proc in procs:
                proc.kill()
                proc.wait()


if __name__ == "__main__":
    main()
