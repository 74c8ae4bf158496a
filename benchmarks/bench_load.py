"""``crackscope run`` against ``bench`` on the same lattice and steps, with and without
competing CPU hogs, with the kernels' thread count picked while the run goes and fixed.

    python benchmarks/bench_load.py [--hogs 2] [--repeat 2] [-- run flags ...]

For each load (none, then ``--hogs`` processes spinning in a Python loop) and each
thread mode (*picked*: ``threads.ThreadPicker``; *fixed*: numba's count, with
``CRACKSCOPE_PICK_THREADS=0``), in turn, ``--repeat`` times:

* *run*: a ``crackscope run --json --profile`` process (default flags
  ``--eps0 0.2 --start homogeneous``: the paper's point and start, the ``standard``
  preset); its whole wall time (start, imports, the kernels' load, the point) and
  the point's own (``wall_s``);
* *bench*: a process that runs ``kernels.sweep_loop`` (the figure ``crackscope bench``
  prints) for the run's steps on the run's lattice (its moving window), all of
  numba's threads, timed after a warm-up.

Each row gives the wall seconds, the bead-updates per wall second of the point and of
the bench and their ratio (*run/bench*: below 1 the run stepped slower than the bare
kernel; steps with a break cost about 2.5 sweeps, so a run is at the kernel's pace
near 0.8), the threads the run took most steps on and how many steps took fewer.
The machine's load average is printed with each row: on a shared machine it is part
of every figure.  Kernels load from numba's disk cache (run ``crackscope bench``
once first).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

BENCH = r"""
import json, sys, time
from crackscope import kernels as K
from crackscope.bench import _coef
from crackscope.lattice import initial_state
from crackscope.params import RunParams
p, columns, steps = RunParams(**json.loads(sys.argv[1])), int(sys.argv[2]), int(sys.argv[3])
s = initial_state(p, columns=columns)
args = (s.buf, s.vbuf, s.ws, s.wh, s.ths, s.thh, _coef(s.buf.dtype), p.crack_row, s.flags)
K.sweep_loop(*args, 2, True)
t0 = time.perf_counter()
K.sweep_loop(*args, steps, True)
print(json.dumps({"bench_s": time.perf_counter() - t0, "beads": s.buf[0].size}))
"""

HOG = "while True: pass"
RUN_FLAGS = ["--eps0", "0.2", "--start", "homogeneous"]


def run_point(flags: list[str], pick: bool) -> dict:
    env = {**os.environ, "CRACKSCOPE_PICK_THREADS": "1" if pick else "0"}
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "crackscope.cli", "run", "--json", "--profile",
                          "--no-progress", *flags], capture_output=True, text=True, check=True,
                         env=env)
    r = json.loads(out.stdout)
    r["process_s"] = time.perf_counter() - t0
    return r


def bench(r: dict) -> dict:
    prof = r["profile"]
    beads = prof["bead_updates"] / r["steps"]
    columns = round(beads / (round(r["params"]["L"] / r["params"]["d"]) + 1)) - 2
    out = subprocess.run([sys.executable, "-c", BENCH, json.dumps(r["params"]), str(columns),
                          str(r["steps"])], capture_output=True, text=True, check=True)
    b = json.loads(out.stdout)
    assert b["beads"] == beads, (b["beads"], beads)  # the run's lattice
    return b


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hogs", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("run_flags", nargs="*", help="flags of crackscope run (after --)")
    a = ap.parse_args()
    flags = a.run_flags or RUN_FLAGS
    print(f"crackscope run --json --profile {' '.join(flags)}; wall seconds, bead-updates per "
          "wall second of the point and of the kernel alone (bench) on its lattice and steps")
    print(f"{'load':<7} {'threads':<7} {'process':>7} {'point':>6} {'bench':>6} {'point/s':>8} "
          f"{'bench/s':>8} {'ratio':>5} {'thr':>3} {'fewer':>6} {'steps':>6}  load avg")
    rates: dict[tuple, list] = {}
    for hogs in (0, a.hogs):
        procs = [subprocess.Popen([sys.executable, "-c", HOG]) for _ in range(hogs)]
        try:
            time.sleep(0.5 if hogs else 0.0)
            for _ in range(a.repeat):
                for pick in (True, False):
                    r = run_point(flags, pick)
                    b = bench(r)
                    prof = r["profile"]
                    point, bench_rate = prof["bead_updates"] / r["wall_s"], \
                        prof["bead_updates"] / b["bench_s"]
                    rates.setdefault((hogs, pick), []).append((point, bench_rate, r["wall_s"]))
                    load = f"{hogs} hog" + ("s" if hogs != 1 else "")
                    print(f"{load:<7} {'picked' if pick else 'fixed':<7} {r['process_s']:7.2f} "
                          f"{r['wall_s']:6.2f} {b['bench_s']:6.2f} {point:8.3g} {bench_rate:8.3g} "
                          f"{point / bench_rate:5.2f} {prof['threads']:3d} "
                          f"{prof['steps_fewer_threads']:6d} {r['steps']:6d}  "
                          f"{os.getloadavg()[0]:.1f}", flush=True)
        finally:
            for proc in procs:
                proc.kill()
                proc.wait()
    print("medians: point wall s, point and bench bead-updates/s, their ratio")
    for (hogs, pick), rows in rates.items():
        point, bench_rate, wall = (statistics.median(c) for c in zip(*rows))
        print(f"{hogs} hogs, {'picked' if pick else 'fixed':<6}  {wall:6.2f} s  {point:8.3g} "
              f"{bench_rate:8.3g}  {point / bench_rate:5.2f}  ({len(rows)} runs)")


if __name__ == "__main__":
    main()
