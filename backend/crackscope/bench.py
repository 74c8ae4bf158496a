"""``crackscope bench``: kernel throughput (numba vs numpy, vs a C loop) and time to
one V point.

Figures are measured, never asserted: run it on a quiet machine.
"""

from __future__ import annotations

import math
import time

import numpy as np

from .lattice import initial_state
from .params import RunParams
from .reference import sweep_np

PAPER = RunParams(eps0=0.2)


def _coef(dtype, hc=0.05, th=0.35):
    return np.array([hc, 0.1, 0.0, th, 0.0], dtype=dtype)


#: kernel modes: which bonds the sweep tests against the threshold
MODES = {"crack layer": False, "all bonds": True}


def unbreakable_run(p: RunParams, accuracy: str = "standard", dtype=None):
    """A run's Simulation of ``p`` (the preset's step and moving window, numba's thread
    count) in which no bond can break, and the arguments of ``kernels.sweep_loop`` on its
    arrays: the run's own step loop (``sim.advance``) and the bare kernel on one lattice."""
    from .accuracy import get_accuracy
    from .stepper import Simulation

    acc = get_accuracy(accuracy)
    sim = Simulation(p, dt_frac=acc.dt_frac, dtype=np.dtype(dtype or acc.np_dtype),
                     window=acc.window, pick_threads=False)
    sim.threshold = math.inf
    s = sim.state
    coef = _coef(s.buf.dtype, hc=sim.hc, th=math.inf)
    return sim, (s.buf, s.vbuf, s.ws, s.wh, s.ths, s.thh, coef, p.crack_row, s.flags)


def kernel_throughput(dtype="float64", steps: int = 400, p: RunParams = PAPER,
                      all_bonds: bool = True) -> tuple[float, float]:
    """Bead-updates per second of the compiled step (check included), threads
    on: per wall second, and per CPU second of all threads together (the
    figure that other load on the machine leaves nearly unchanged)."""
    from . import kernels as K

    s = initial_state(p, dtype=np.dtype(dtype))
    coef = _coef(s.buf.dtype)
    args = (s.buf, s.vbuf, s.ws, s.wh, s.ths, s.thh, coef, p.crack_row, s.flags)
    K.sweep_loop(*args, 2, all_bonds)  # warm
    c0, t0 = time.process_time(), time.perf_counter()
    K.sweep_loop(*args, steps, all_bonds)
    c1, t1 = time.process_time(), time.perf_counter()
    work = steps * p.beads
    return work / (t1 - t0), work / max(c1 - c0, 1e-9)


#: the lattices of the C comparison: the paper's strip, and one four times as tall
TABLE_LATTICES = (PAPER, RunParams(eps0=0.2, L=800, W=1600, a0=400))
#: bead-updates each figure of the C comparison measures
TABLE_WORK = 4e8
#: the two clocks of every kernel figure (``kernel_throughput``, ``Anchor.throughput``)
CLOCKS = ("wall", "cpu")


def anchor_table(anchor, lattices=TABLE_LATTICES, repeat: int = 3,
                 work: float = TABLE_WORK) -> dict:
    """Bead-updates/s of the C loop (``anchor.Anchor``, or None: no C column) and of
    our kernel in each mode, float64 and float32, on each lattice.

    Each of the ``repeat`` rounds measures the C loop and every mode back to back,
    in an order that reverses from one round to the next, and each ratio is taken
    within one round: it compares figures of the same few seconds, so a machine
    whose speed swings between rounds moves both sides.  A figure is the median of
    the rounds; a ratio is given as its median and its range over the rounds."""
    from numba import get_num_threads

    threads = get_num_threads()
    names = ("C", *MODES) if anchor is not None else tuple(MODES)
    rows = []
    for p in lattices:
        steps = max(20, int(work / p.beads))
        for dtype in ("float64", "float32"):
            runs = {name: [] for name in names}
            for r in range(repeat):
                for name in names if r % 2 == 0 else names[::-1]:
                    if name == "C":
                        runs[name].append(anchor.throughput(dtype, steps, p.n, p.columns - 1,
                                                            threads))
                    else:
                        runs[name].append(kernel_throughput(dtype, steps, p, MODES[name]))
            row = {"lattice": [p.columns, p.n + 1], "dtype": dtype, "steps": steps}
            for name, figures in runs.items():
                row[name] = {clock: median([f[k] for f in figures])
                             for k, clock in enumerate(CLOCKS)}
                row[name]["runs"] = [dict(zip(CLOCKS, f)) for f in figures]
                if name != "C" and anchor is not None:
                    row[name]["ratio"] = {clock: spread([f[k] / c[k] for f, c in
                                                         zip(figures, runs["C"])])
                                          for k, clock in enumerate(CLOCKS)}
            rows.append(row)
    return {"threads": threads, "repeat": repeat, "rows": rows}


def median(xs: list[float]) -> float:
    return float(np.median(xs))


def spread(xs: list[float]) -> dict:
    """Median, least and largest of a measured quantity."""
    return {"median": median(xs), "min": min(xs), "max": max(xs)}


def table_report(table: dict, anchor_note: str = "") -> str:
    """The C comparison as text: one line per lattice and dtype, per wall second and
    per CPU second, each of our modes with its ratio to the C loop (median of the
    rounds, and its range)."""
    lines = [f"bead-updates/s, {table['threads']} threads, median of {table['repeat']} "
             "interleaved rounds; ratio = ours / C loop in the same round: median [range]"]
    if anchor_note:
        lines.append(f"  (no C column: {anchor_note})")
    for clock in CLOCKS:
        lines.append(f"per {'wall' if clock == 'wall' else 'CPU'} second:")
        head = f"  {'lattice':<12} {'dtype':<8} {'C loop':>9}"
        lines.append(head + "".join(f"  {m:>11} {'ratio':>18}" for m in MODES))
        for row in table["rows"]:
            c = row["C"][clock] if "C" in row else None
            cols, rows = row["lattice"]
            line = f"  {cols:>5} x {rows:<4} {row['dtype']:<8} " + (f"{c:9.3g}" if c else f"{'-':>9}")
            for m in MODES:
                line += f"  {row[m][clock]:11.3g} "
                if c:
                    r = row[m]["ratio"][clock]
                    line += f"{r['median']:5.2f}x [{r['min']:.2f}-{r['max']:.2f}]"
                else:
                    line += f"{'-':>18}"
            lines.append(line)
    return "\n".join(lines)


def numpy_throughput(steps: int = 30, p: RunParams = PAPER) -> float:
    """The same update, numpy-vectorised (one step per Python call)."""
    s = initial_state(p)
    u = s.buf[0]
    t0 = time.perf_counter()
    for _ in range(steps):
        u, _ = sweep_np(u, s.ws, s.wh, 0.05, 0.35)
    return steps * p.beads / (time.perf_counter() - t0)


def time_to_point(preset: str, p: RunParams = PAPER) -> dict:
    from .run import run_point

    r = run_point(p, preset, profile=True)
    return {"preset": preset, "V": r.V, "V_err": r.V_err, "stop_reason": r.stop_reason,
            "wall_s": r.wall_s, "steps": r.steps, "breaks": r.breaks_stretch + r.breaks_shear,
            "profile": r.profile}


def warm_up_seconds() -> float:
    """Load (or, the first time ever, compile) every kernel a run needs."""
    from .run import run_point

    t0 = time.perf_counter()
    run_point(RunParams(L=8, W=16, a0=4, eps0=0.3), "standard", full_strip=True)
    run_point(RunParams(L=8, W=16, a0=4, eps0=0.3), "preview", full_strip=True)
    run_point(RunParams(L=8, W=16, a0=4, eps0=0.3), "standard", full_strip=True, start="steady")
    return time.perf_counter() - t0


def measure_all(presets: list[str], p: RunParams = PAPER, steps: int | None = None) -> dict:
    """Every figure of ``crackscope bench``: kernel throughputs per mode and dtype on
    ``p``'s lattice, numpy's, and a V point per preset."""
    steps = steps or max(20, int(1.3e8 / p.beads))
    out = {"warm_up_s": warm_up_seconds(), "lattice": [p.columns, p.n + 1], "steps": steps,
           "params": {"L": p.L, "W": p.W, "a0": p.a0, "eps0": p.eps0}, "kernels": {}}
    for mode, all_bonds in MODES.items():
        for dtype in ("float64", "float32"):
            wall, cpu = kernel_throughput(dtype, steps, p, all_bonds)
            out["kernels"][f"{mode}, {dtype}"] = {"wall": wall, "cpu": cpu}
    out["numpy_float64"] = numpy_throughput(p=p)
    out["numba_over_numpy"] = out["kernels"]["all bonds, float64"]["wall"] / out["numpy_float64"]
    out["points"] = [time_to_point(name, p) for name in presets]
    return out


def text_report(out: dict) -> str:
    cols, rows = out["lattice"]
    q = out["params"]
    lines = [f"kernel load/compile       {out['warm_up_s']:.2f} s (first call in this process)",
             f"lattice {cols} x {rows} beads, {out['steps']} sweeps, bead-updates per second",
             "  (per wall second, and per CPU second of all threads: the latter holds under load)"]
    for name, r in out["kernels"].items():
        lines.append(f"  {name:<24} {r['wall']:.3g}   {r['cpu']:.3g} per CPU s")
    lines.append(f"  numpy float64            {out['numpy_float64']:.3g}")
    lines.append(f"  numba / numpy            {out['numba_over_numpy']:.1f}x")
    if out["points"]:
        lines.append(f"one V point at eps0 = {q['eps0']:g}, L = {q['L']:g}, W = {q['W']:g}, "
                     f"a0 = {q['a0']:g}:")
    for pt in out["points"]:
        lines.append(f"  {pt['preset']:<10} V = {pt['V']:.5g} ± {pt['V_err']:.2g}  "
                     f"{pt['wall_s']:.2f} s  ({pt['steps']} steps, {pt['breaks']} breaks, "
                     f"{pt['stop_reason']})")
        lines.append("             " + profile_line(pt["profile"]))
    return "\n".join(lines)


def profile_line(prof: dict) -> str:
    """Where a run's wall time went (``RunResult.profile``): in parallel kernels (the
    accepted sweeps, and the sweeps and interpolation of steps with a break), in the
    serial part of the compiled loop (the crossing search and bookkeeping of a break,
    the loop's own work) and in Python; and the overall rate."""
    wall = prof["wall_s"]
    share = lambda x: 100.0 * x / wall if wall > 0 else 0.0  # noqa: E731
    serial = prof["break_serial_s"]
    parallel_break = prof["break_s"] - serial
    rest = prof["compiled_s"] - prof["sweep_s"] - prof["break_s"]
    return (f"parallel: sweeps {share(prof['sweep_s']):.0f} %, steps with a break "
            f"{share(parallel_break):.0f} %; serial: crossing search {share(serial):.0f} %, "
            f"other compiled {share(rest):.0f} %, Python {share(wall - prof['compiled_s']):.0f} %"
            f"; {prof['threads']} threads ({prof['steps_fewer_threads']} steps on fewer), "
            f"{prof['bead_updates'] / wall:.3g} bead-updates/s overall")
