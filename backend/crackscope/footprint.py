"""What a run will allocate, and the numbers its dtype can hold, checked before it starts.

``Simulation`` calls ``check_numbers`` and ``check_memory`` before it allocates anything,
so every run path (live, CLI, sweep jobs, reproduce) is refused the same way: with a
``RunRefused`` (a ``ValueError``) whose message holds the estimate or the quantity that
does not fit, and whose ``field`` names the parameter to change.  The estimate sizes the
arrays from ``lattice.state_shapes``, the shapes ``initial_state`` allocates, so the two
cannot drift apart.
"""

from __future__ import annotations

import math
import os

import numpy as np

from .lattice import state_nbytes
from .params import check_beads
from .starts import field_bytes

#: Share of the machine's memory the runs of one process may take together.
MEMORY_SHARE = 0.5
#: Break events kept per site of tip path, and the path the history is sized for (in L).
EVENTS_PER_SITE = 3
HISTORY_PATH_L = 64
EVENT_BYTES = 5 * 8


class RunRefused(ValueError):
    """A run the engine will not start; ``field`` names the parameter to change."""

    def __init__(self, msg: str, field: str = "L"):
        super().__init__(msg)
        self.field = field


def machine_memory() -> int:
    """Physical memory of this machine in bytes (0 where it cannot be read)."""
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - not POSIX
        return 0


def default_memory_budget(concurrent_runs: int = 1) -> int:
    """Bytes one run may allocate when its caller gives no budget (the server and the
    CLI give the ``memory_budget`` setting where it is set): MEMORY_SHARE of the
    machine's memory split among ``concurrent_runs`` side by side."""
    total = machine_memory() or 8 << 30
    return int(MEMORY_SHARE * total / max(1, concurrent_runs))


def state_columns(p, window, start: str = "homogeneous") -> int:
    """Columns the lattice holds: the whole strip, or the moving window (from the
    homogeneous start, wide enough for the whole initial crack; from the others, in
    place around the tip)."""
    if window is None:
        return p.columns
    behind, ahead, chunk = window.columns(p)
    if start != "homogeneous":
        return behind + ahead + chunk
    return max(behind + ahead + chunk, p.crack_cols + ahead + 1)


def run_bytes(p, *, dtype, effects, window, event_capacity: int = 4096,
              start: str = "homogeneous") -> dict[str, int]:
    """Bytes a Simulation of ``p`` allocates, by part (``total`` sums them).

    ``state``: the lattice arrays; ``scratch``: the largest temporaries (the copy a
    window shift makes, the float64 copies of the energy terms, the float64 draws of
    disordered thresholds); ``events``: the event buffer and a tip history of
    ``HISTORY_PATH_L`` strip heights of path; ``start``: the field of a steady or
    relaxed start while it is solved (``starts.field_bytes``), 0 from the homogeneous.
    """
    nc, n = state_columns(p, window, start), p.n
    disorder = effects.disorder_width > 0
    grid = (nc + 2) * (n + 1)
    size = np.dtype(dtype).itemsize
    state = state_nbytes(nc, n, dtype, inertia=effects.mass > 0, disorder=disorder)
    scratch = grid * size
    if effects.energy:
        scratch = max(scratch, 5 * grid * 8)
    if disorder:
        scratch = max(scratch, 3 * grid * 8)
    events = event_capacity * EVENT_BYTES + EVENTS_PER_SITE * HISTORY_PATH_L * n * EVENT_BYTES
    parts = {"state": state, "scratch": scratch, "events": events,
             "start": 0 if start == "homogeneous" else field_bytes(nc, n)}
    parts["total"] = sum(parts.values())
    parts["columns"], parts["rows"] = nc, n + 1
    return parts


def describe_bytes(b: float) -> str:
    return f"{b / 2**30:.2f} GiB" if b >= 2**30 else f"{b / 2**20:.1f} MiB"


def check_memory(p, *, dtype, effects, window, event_capacity: int = 4096,
                 budget: float | None = None, start: str = "homogeneous") -> dict[str, int]:
    """The estimate of ``run_bytes``; RunRefused when it is over ``budget`` bytes
    (None: ``default_memory_budget()``) or when it holds more beads than
    ``p.max_beads`` (the beads it allocates, not the whole strip's)."""
    est = run_bytes(p, dtype=dtype, effects=effects, window=window,
                    event_capacity=event_capacity, start=start)
    limit = default_memory_budget() if budget is None else budget
    if est["total"] > limit:
        where = "moving window" if window is not None else "strip"
        raise RunRefused(
            f"this run would allocate about {describe_bytes(est['total'])} ({where} of "
            f"{est['columns']} columns x {est['rows']} rows, {np.dtype(dtype).name}), over "
            f"the memory budget of {describe_bytes(limit)} (CRACKSCOPE_MEMORY_BUDGET); "
            "use a smaller L/d", field="L")
    try:
        check_beads(est["columns"] * est["rows"], "moving window" if window is not None
                    else "lattice", p.max_beads)
    except ValueError as e:
        raise RunRefused(str(e), field="L") from None
    return est


def check_numbers(p, dtype, hc: float) -> None:
    """RunRefused when a derived quantity overflows or underflows: the time step and
    time unit in float64 (the clock) and in ``dtype`` (the kernels' step), the strains
    in ``dtype``, the energy scale G in float64."""
    fi, f64 = np.finfo(dtype), np.finfo(np.float64)
    name = np.dtype(dtype).name
    with np.errstate(all="ignore"):
        time_unit = p.eta / p.k
        checks = [
            ("eps0", "the grip displacement eps0 d", p.eps0 * p.d, fi),
            ("eps_c", "the break elongation eps_c d", p.eps_c * p.d, fi),
            ("L", "the grip displacement eps0 L", p.eps0 * p.L, fi),
            ("E", "the stiffness k = E d", p.k, f64),
            ("eta", "the time unit eta/k", time_unit, f64),
            ("eta", "the speed unit V0 = d k/eta", p.V0, f64),
            ("eta", "the time step dt = h eta/k", hc * time_unit, fi),
            ("E", "the energy release rate G = E eps0^2 L/2", p.G, f64),
            ("E", "the fracture energy G0 = E eps_c^2 L/2", p.G0, f64),
        ]
    for field, what, value, info in checks:
        dt_name = "float64" if info is f64 else name
        kind = None
        if not math.isfinite(value) or value > float(info.max) / 16:
            kind = f"overflows {dt_name} (above its largest number / 16)"
        elif value < float(info.tiny) / float(info.eps):
            kind = f"underflows {dt_name} (below its smallest normal number / epsilon)"
        if kind:
            raise RunRefused(f"{what} = {value:.3g} {kind}; change {field}", field=field)
