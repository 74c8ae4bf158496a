"""The run's step loop against the bare kernel, in short interleaved rounds in one process.

    PYTHONPATH=backend python benchmarks/bench_loops.py [--rounds 12] [--L 200,800]
                                                        [--dtypes float64,float32]
                                                        [--parts buffers,threads]

On each L's ``standard`` moving window (L = 200: 602 x 201 beads, L = 800: 2602 x 801),
with no bond able to break, bead-updates per wall second:

buffers  *kernel*: ``kernels.sweep_loop``, the figure ``crackscope bench`` prints (two
         buffers in turn, the check on the state it reads); *run loop*: ``kernels.advance``,
         the loop a run steps (it keeps the previous state for the break interpolation:
         three buffers in turn); two designs compiled here, not part of crackscope:
         *new-state check* (two buffers: each step checks the state it writes instead, by a
         second pass over each column) and *safe 9 of 10* (three buffers, but a step writes
         over the previous state, as two buffers would, unless it is the tenth: the best a
         loop could do that proved most steps free of a crossing before taking them)
threads  the run loop on one thread and on numba's count, in turn

Each round runs every variant once (about 2e8 bead-updates each), the order reversed
from one round to the next; each ratio is taken within its round and printed as its
median [min-max] over the rounds.  The machine's load average is printed: on a shared
machine it is part of every figure.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import time

import numpy as np
from numba import get_num_threads, njit, prange

import crackscope.stepper as stepper
from crackscope import kernels as K
from crackscope.bench import unbreakable_run
from crackscope.params import RunParams
from crackscope.threads import running_on

WORK = 2e8


@njit(inline="always")
def check_new_column(I, dst, ws, wh, th, left):
    n = dst.shape[1] - 1
    crossed = False
    for j in range(n):
        crossed |= (ws[I, j] != 0) & (dst[I, j + 1] - dst[I, j] >= th)
    if left:
        for j in range(1, n):
            hl = dst[I - 1, j] - dst[I, j]
            crossed |= (wh[I, j] != 0) & ((hl >= th) | (hl <= -th))
    return crossed


@njit(parallel=True)
def sweep_checking_new(src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row, flags, clean):
    """One step, then the threshold test of every bond of the new state: each thread a
    block of columns, the shear bonds across blocks' edges after."""
    nc, blocks, th = src.shape[0] - 2, get_num_threads(), coef[3]
    hits = 0
    for b in prange(blocks):
        lo, hi = 1 + b * nc // blocks, 1 + (b + 1) * nc // blocks
        for I in range(lo, hi):
            K.column_beads(I, src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row, clean[I],
                           False, False, False, False)
            c = check_new_column(I, dst, ws, wh, th, I > lo)
            flags[I] = c
            hits += c
    for b in range(1, blocks):
        I = 1 + b * nc // blocks
        flags[I] |= check_new_column(I, dst, ws, wh, th, True)
    return hits


@njit
def loop_checking_new(buf, vbuf, ws, wh, ths, thh, coef, m_row, flags, steps):
    clean = np.zeros(buf.shape[1], np.uint8)
    K.mark_clean(ws, wh, m_row, clean)
    for s in range(steps):
        a, b = s % 2, 1 - s % 2
        sweep_checking_new(buf[a], buf[b], vbuf[a], vbuf[b], ws, wh, ths, thh, coef, m_row,
                           flags, clean)


@njit
def loop_mostly_two(buf, vbuf, ws, wh, ths, thh, coef, m_row, flags, steps, every):
    clean = np.zeros(buf.shape[1], np.uint8)
    K.mark_clean(ws, wh, m_row, clean)
    prev, cur, spare, safe = 0, 1, 2, False
    for s in range(steps):
        dst = prev if safe else spare
        K.sweep(buf[cur], buf[dst], vbuf[cur], vbuf[dst], ws, wh, ths, thh, coef, m_row, True,
                flags, clean, True, True, False, False)
        if not safe:
            spare = prev
        prev, cur, safe = cur, dst, s % every != 0


def variants(L: float, dtype: str, part: str) -> tuple[dict, int]:
    sim, args = unbreakable_run(RunParams(eps0=0.2, L=L, W=2 * L, a0=L / 2), dtype=dtype)
    steps = max(10, int(WORK / sim.state.buf[0].size))
    run_loop = lambda: sim.advance(max_steps=steps)  # noqa: E731
    if part == "buffers":
        found = {"kernel": lambda: K.sweep_loop(*args, steps, True), "run loop": run_loop,
                 "new-state check": lambda: loop_checking_new(*args, steps),
                 "safe 9 of 10": lambda: loop_mostly_two(*args, steps, 10)}
    else:
        def on(threads):
            def go():
                with running_on(threads):
                    run_loop()
            return go
        found = {f"{t} thread{'s' if t > 1 else ''}": on(t)
                 for t in sorted({1, get_num_threads()})}
    return found, steps * sim.state.buf[0].size


def measure(found: dict, work: int, rounds: int) -> dict:
    for f in found.values():
        f()  # compile or load, and touch the buffers
    rates = {name: [] for name in found}
    names = list(found)
    for r in range(rounds):
        for name in names if r % 2 == 0 else names[::-1]:
            t0 = time.perf_counter()
            found[name]()
            rates[name].append(work / (time.perf_counter() - t0))
    return rates


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=12)
    ap.add_argument("--L", default="200,800")
    ap.add_argument("--dtypes", default="float64,float32")
    ap.add_argument("--parts", default="buffers,threads")
    a = ap.parse_args()
    # the threads part sets the count around the run loop itself
    stepper.running_on = lambda threads: contextlib.nullcontext()
    for part in a.parts.split(","):
        for L in (float(x) for x in a.L.split(",")):
            for dtype in a.dtypes.split(",") if part == "buffers" else ["float64"]:
                found, work = variants(L, dtype, part)
                rates = measure(found, work, a.rounds)
                first = np.array(next(iter(rates.values())))
                print(f"{part}, L = {L:g}, {dtype}, {a.rounds} rounds, load "
                      f"{os.getloadavg()[0]:.1f}: bead-updates/s median, and / "
                      f"{next(iter(rates))} per round")
                for name, got in rates.items():
                    ratio = np.array(got) / first
                    print(f"  {name:<16} {np.median(got):9.3g}   {np.median(ratio):.2f} "
                          f"[{ratio.min():.2f}-{ratio.max():.2f}]", flush=True)


if __name__ == "__main__":
    main()
