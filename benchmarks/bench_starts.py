"""What a V point and a whole curve cost, per preset and per start, and what a process
costs to start.

    PYTHONPATH=backend python benchmarks/bench_starts.py [--skip-homogeneous] [--parts ...]

Parts (default: all):
  point    one V point at the paper's defaults (eps0 = 0.2) per preset, from the steady
           start and from the paper's homogeneous start: wall s, compute s, steps,
           bead-updates, error against the exact steady solver
  slow     the slow point eps0 = 0.05 (1.7 x the lower bound), both starts, standard
  curve    the 12-point curve eps0 = 0.05 ... 0.34 (standard, quick) on two worker processes
           (the sweep's local pool does the same), both starts, and the real
           ``crackscope sweep`` command with the preset's start
  startup  interpreter start-up: ``import crackscope.cli``, ``crackscope run --help``,
           and a whole ``crackscope run --accuracy quick`` process

Wall times depend on what else the machine runs: say so with the figures.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import multiprocessing
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from crackscope.accuracy import PRESETS
from crackscope.params import RunParams
from crackscope.run import run_point
from crackscope.steady import steady_for_G

BACKEND = Path(__file__).resolve().parents[1] / "backend"
CURVE = [float(f"{e:.12g}") for e in np.linspace(0.05, 0.34, 12)]


def exact_V(p: RunParams) -> float:
    return steady_for_G(p, p.G_over_G0).V


def point_row(p: RunParams, preset: str, start: str) -> str:
    t0 = time.perf_counter()
    r = run_point(p, preset, start=start, profile=True)
    wall = time.perf_counter() - t0
    err = r.V / exact_V(p) - 1
    return (f"| {p.eps0:g} | {preset} | {start} | {r.V:.6g} | {err:+.3%} | {r.stop_reason} | "
            f"{r.steps} | {r.profile['bead_updates']:.3g} | {r.profile['compiled_s']:.2f} | "
            f"{wall:.2f} |")


def points(eps0: float, presets, starts) -> None:
    print("| eps0 | preset | start | V | error vs steady solver | stop | steps | "
          "bead-updates | compiled s | wall s |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    p = RunParams(eps0=eps0)
    for preset in presets:
        for start in starts:
            print(point_row(p, preset, start), flush=True)


def _curve_point(eps0: float, preset: str, start: str) -> tuple[float, float, int]:
    t0 = time.perf_counter()
    r = run_point(RunParams(eps0=eps0), preset, start=start)
    return r.V, time.perf_counter() - t0, r.steps


def curve(preset: str, starts) -> None:
    for start in starts:
        t0 = time.perf_counter()
        # spawned workers, as the sweep's local pool: OpenMP does not survive a fork
        with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
            rows = list(pool.map(_curve_point, CURVE, [preset] * 12, [start] * 12))
        wall = time.perf_counter() - t0
        slowest = max(rows, key=lambda r: r[1])
        print(f"12-point curve, {preset}, start {start}: {wall:.1f} s on 2 workers "
              f"(slowest point {slowest[1]:.1f} s, {sum(r[2] for r in rows)} steps in all)",
              flush=True)
        errs = [r[0] / exact_V(RunParams(eps0=e)) - 1 for r, e in zip(rows, CURVE)]
        print(f"  error against the steady solver: largest {max(errs, key=abs):+.3%} "
              f"({' '.join(f'{e:+.3%}' for e in errs)})")
        if start == starts[0]:
            first = rows
        else:
            worst = max(abs(a[0] / b[0] - 1) for a, b in zip(rows, first))
            print(f"  largest V difference between the starts: {worst:.3%}")
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "crackscope.cli", "sweep", "--eps0",
                        "0.05:0.34:12", "--accuracy", preset, "--workers", "2", "--quiet",
                        "--db", f"{tmp}/s.db", "--out", f"{tmp}/out"], check=True,
                       env={**os.environ, "PYTHONPATH": str(BACKEND)}, capture_output=True)
        print(f"crackscope sweep --eps0 0.05:0.34:12 --accuracy {preset} --workers 2 "
              f"(start {PRESETS[preset].start}): {time.perf_counter() - t0:.1f} s, whole process")


def startup() -> None:
    env = {**os.environ, "PYTHONPATH": str(BACKEND)}
    for label, argv in (("import crackscope.cli", ["-c", "import crackscope.cli"]),
                        ("crackscope run --help", ["-m", "crackscope.cli", "run", "--help"]),
                        ("crackscope run --accuracy quick (eps0 = 0.2)",
                         ["-m", "crackscope.cli", "run", "--accuracy", "quick", "--json"])):
        best = []
        for _ in range(3):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, *argv], env=env, check=True, capture_output=True)
            best.append(time.perf_counter() - t0)
        print(f"{label}: {min(best):.2f} s (best of 3; {', '.join(f'{b:.2f}' for b in best)})",
              flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--parts", nargs="+", default=["point", "slow", "curve", "startup"],
                    choices=["point", "slow", "curve", "startup"])
    ap.add_argument("--presets", nargs="+", default=list(PRESETS), choices=list(PRESETS))
    ap.add_argument("--curve-presets", nargs="+", default=["standard", "quick"],
                    choices=list(PRESETS), help="presets of the 12-point curve")
    ap.add_argument("--skip-homogeneous", action="store_true",
                    help="only the steady start (the homogeneous one is the slow baseline)")
    a = ap.parse_args(argv)
    starts = ["steady"] if a.skip_homogeneous else ["steady", "homogeneous"]
    run_point(RunParams(L=8, W=16, a0=4, eps0=0.3), "standard", start="steady")  # warm up
    print(f"load average at start: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores\n")
    if "point" in a.parts:
        points(0.2, a.presets, starts)
    if "slow" in a.parts:
        print()
        points(0.05, ["standard"], starts)
    if "curve" in a.parts:
        print()
        for preset in a.curve_presets:
            curve(preset, starts)
    if "startup" in a.parts:
        print()
        startup()
    print(f"\nload average at end: {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
