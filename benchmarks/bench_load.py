"""``crackscope run`` against ``bench`` on the same lattice and steps, with and without
competing CPU hogs, with the kernels' thread count picked while the run goes and fixed.

    python benchmarks/bench_load.py [--hogs 2] [--repeat 2] [--threads both|picked|fixed]
                                    [-- run flags ...]

For each load (none, then ``--hogs`` processes spinning in a Python loop) and each
thread mode (``--threads``; *picked*: ``threads.ThreadPicker``; *fixed*: numba's count, with
``CRACKSCOPE_PICK_THREADS=0``), in turn, ``--repeat`` times:

* *run*: a ``crackscope run --json --profile`` process (default flags
  ``--eps0 0.2 --start homogeneous``: the paper's point and start, the ``standard``
  preset); its whole wall time (start, imports, the kernels' load, the point) and
  the point's own (``wall_s``);
* *kernel*: a process that runs, on the run's lattice (its moving window) and for the
  run's steps, all of numba's threads, after a warm-up: ``kernels.sweep_loop`` (the
  figure ``crackscope bench`` prints: two buffers in turn) and the run's own step loop
  ``kernels.advance`` with no bond able to break (it keeps the previous state for the
  break interpolation: three buffers in turn), in an order that alternates per row.

Each row gives the wall seconds, the bead-updates per wall second of the point and of
the kernel, *point/kernel* (the point's wall over steps x beads / the kernel's rate: 1 at
the bare kernel's pace; steps with a break cost about 2.5 sweeps)
and *loop/kernel* (the run's loop against the bare kernel), the threads the run took most
steps on and how many steps took fewer.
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
from crackscope.bench import unbreakable_run
from crackscope.params import RunParams
r = json.loads(sys.argv[1])
loop_first, steps = sys.argv[2] == "1", r["steps"]
sim, args = unbreakable_run(RunParams(**r["params"]), r["accuracy"])
s = sim.state
def kernel():
    K.sweep_loop(*args, steps, True)
def loop():
    sim.advance(max_steps=steps)
K.sweep_loop(*args, 2, True)
sim.advance(max_steps=2)
out = {"beads": s.buf[0].size}
for name, f in (("loop", loop), ("kernel", kernel))[::1 if loop_first else -1]:
    t0 = time.perf_counter()
    f()
    out[name + "_s"] = time.perf_counter() - t0
print(json.dumps(out))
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


def bench(r: dict, loop_first: bool) -> dict:
    out = subprocess.run([sys.executable, "-c", BENCH, json.dumps(r), "1" if loop_first else "0"],
                         capture_output=True, text=True, check=True)
    b = json.loads(out.stdout)
    assert b["beads"] * r["steps"] == r["profile"]["bead_updates"], b  # the run's lattice
    return b


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hogs", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--threads", choices=("both", "picked", "fixed"), default="both")
    ap.add_argument("run_flags", nargs="*", help="flags of crackscope run (after --)")
    a = ap.parse_args()
    flags = a.run_flags or RUN_FLAGS
    picks = {"both": (True, False), "picked": (True,), "fixed": (False,)}[a.threads]
    print(f"crackscope run --json --profile {' '.join(flags)}; wall seconds; bead-updates per "
          "wall second of the point and of the bare kernel on its lattice and steps")
    print(f"{'load':<7} {'threads':<7} {'process':>7} {'point':>6} {'kernel':>6} {'loop':>6} "
          f"{'point/s':>8} {'kernel/s':>8} {'point/kernel':>12} {'loop/kernel':>11} {'thr':>3} "
          f"{'fewer':>6} {'steps':>6}  load avg")
    rows: dict[tuple, list] = {}
    for hogs in dict.fromkeys((0, a.hogs)):  # --hogs 0: the quiet rows alone
        procs = [subprocess.Popen([sys.executable, "-c", HOG]) for _ in range(hogs)]
        try:
            time.sleep(0.5 if hogs else 0.0)
            for i in range(a.repeat):
                for pick in picks:
                    r = run_point(flags, pick)
                    b = bench(r, loop_first=i % 2 == 1)
                    prof = r["profile"]
                    ratios = (r["wall_s"] / b["kernel_s"], b["loop_s"] / b["kernel_s"],
                              r["process_s"] / b["kernel_s"])
                    rows.setdefault((hogs, pick), []).append((r["wall_s"], *ratios))
                    load = f"{hogs} hog" + ("s" if hogs != 1 else "")
                    print(f"{load:<7} {'picked' if pick else 'fixed':<7} {r['process_s']:7.2f} "
                          f"{r['wall_s']:6.2f} {b['kernel_s']:6.2f} {b['loop_s']:6.2f} "
                          f"{prof['bead_updates'] / r['wall_s']:8.3g} "
                          f"{prof['bead_updates'] / b['kernel_s']:8.3g} {ratios[0]:12.2f} "
                          f"{ratios[1]:11.2f} {prof['threads']:3d} "
                          f"{prof['steps_fewer_threads']:6d} {r['steps']:6d}  "
                          f"{os.getloadavg()[0]:.1f}", flush=True)
        finally:
            for proc in procs:
                proc.kill()
                proc.wait()
    print("medians [range]: point wall s; point/kernel; loop/kernel; process/kernel")
    for (hogs, pick), got in rows.items():
        cols = [f"{statistics.median(c):.2f} [{min(c):.2f}-{max(c):.2f}]" for c in zip(*got)]
        print(f"{hogs} hogs, {'picked' if pick else 'fixed':<6}  " + ";  ".join(cols)
              + f"  ({len(got)} runs)")


if __name__ == "__main__":
    main()
