"""``crackscope bench``: kernel throughput (numba vs numpy) and time to one V point.

Figures are measured, never asserted: run it on a quiet machine.
"""

from __future__ import annotations

import time

import numpy as np

from .lattice import initial_state
from .params import RunParams
from .reference import sweep_np

PAPER = RunParams(eps0=0.2)


def _coef(dtype, hc=0.05, th=0.35):
    return np.array([hc, 0.1, 0.0, th, 0.0], dtype=dtype)


def kernel_throughput(dtype="float64", steps: int = 400, p: RunParams = PAPER) -> float:
    """Bead-updates per second of the compiled step (check included), threads on."""
    from . import kernels as K

    s = initial_state(p, dtype=np.dtype(dtype))
    coef = _coef(s.buf.dtype)
    loop = K.sweep_loop
    loop(s.buf, s.vbuf, s.ws, s.wh, s.ths, s.thh, coef, p.crack_row, s.flags, 2)  # warm
    t0 = time.perf_counter()
    loop(s.buf, s.vbuf, s.ws, s.wh, s.ths, s.thh, coef, p.crack_row, s.flags, steps)
    return steps * p.beads / (time.perf_counter() - t0)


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

    r = run_point(p, preset)
    return {"preset": preset, "V": r.V, "V_err": r.V_err, "stop_reason": r.stop_reason,
            "wall_s": r.wall_s, "steps": r.steps}


def warm_up_seconds() -> float:
    """Load (or, the first time ever, compile) every kernel a run needs."""
    from .run import run_point

    t0 = time.perf_counter()
    run_point(RunParams(L=8, W=16, a0=4, eps0=0.3), "standard", full_strip=True)
    run_point(RunParams(L=8, W=16, a0=4, eps0=0.3), "preview", full_strip=True)
    return time.perf_counter() - t0


def measure_all(presets: list[str]) -> dict:
    """Every figure of ``crackscope bench``: kernel throughputs and a V point per preset."""
    out = {"warm_up_s": warm_up_seconds()}
    out["numba_float64"] = kernel_throughput("float64")
    out["numba_float32"] = kernel_throughput("float32")
    out["numpy_float64"] = numpy_throughput()
    out["numba_over_numpy"] = out["numba_float64"] / out["numpy_float64"]
    out["points"] = [time_to_point(name) for name in presets]
    return out


def text_report(out: dict) -> str:
    lines = [
        f"kernel load/compile       {out['warm_up_s']:.2f} s (first call in this process)",
        f"paper size {PAPER.columns} x {PAPER.n + 1} beads, bead-updates per second:",
        f"  numba float64           {out['numba_float64']:.3g}",
        f"  numba float32           {out['numba_float32']:.3g}",
        f"  numpy float64           {out['numpy_float64']:.3g}",
        f"  numba / numpy           {out['numba_over_numpy']:.1f}x",
        "one V point at eps0 = 0.2, paper defaults:",
    ]
    for pt in out["points"]:
        lines.append(f"  {pt['preset']:<10} V = {pt['V']:.5g} ± {pt['V_err']:.2g}  "
                     f"{pt['wall_s']:.2f} s  ({pt['steps']} steps, {pt['stop_reason']})")
    return "\n".join(lines)
