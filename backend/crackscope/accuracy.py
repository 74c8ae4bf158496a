"""Accuracy presets: each a documented choice of step, precision, window and
steadiness tolerance.  The numbers come from ``crackscope accuracy`` (see the
README, "What accuracy costs")."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from .window import Window


@dataclass(frozen=True)
class Accuracy:
    name: str
    dt_frac: float            # step as a fraction of the Euler limit eta/(4k)
    dtype: str                # "float64" or "float32"
    window: Window | None     # moving window, or None for the full strip
    steady_tol: float | None  # stop once V is stable to this (relative); None: run to the edge
    extrapolate: bool = False  # run at dt and dt/2, report V* = 2 V(dt/2) - V(dt)
    # the tip advances at most this many sites per step (the step follows the
    # crack, stepcontrol.py); None: the fixed step dt_frac (convergence ladders)
    sites_per_step: float | None = None
    V_bound: float = math.inf  # stated relative error bound on V, across the curve
    # the initial state of a V point (starts.py): "steady" skips the transient (measured
    # to give the homogeneous start's V within V_bound, docs/accuracy.md); a run whose
    # history is shown starts homogeneous (run_point)
    start: str = "homogeneous"
    # blocks of the speed fit (observers/tip.py) for the steady start, in L (None: the
    # default); that start's transient is a few sites, the paper's up to a strip
    # relaxation time (docs/accuracy.md, "Starts")
    steady_block_L: float | None = None

    @property
    def np_dtype(self):
        return np.dtype(self.dtype)

    def with_(self, **changes) -> "Accuracy":
        return replace(self, **changes)


#: The speed fit's blocks for the steady start (its transient is a few sites, measured at
#: L/d = 200 from eps0 = 0.05 to 0.34: docs/accuracy.md), a quarter of the default's;
#: ``precise`` keeps the default (what is left of the transient over the shorter
#: path, up to 0.1 % at eps0 = 0.1, is its whole bound).
STEADY_BLOCK_L = 1 / 32

#: Forward Euler's error in V is first order in the tip advance per step,
#: |dV/V| <= 0.5 V dt/d from the slow end to 0.998 eps_c (docs/accuracy.md), so
#: every preset bounds V dt/d as well as dt.  The Richardson pair (dt, dt/2)
#: leaves a residual of about 2 (dV/V)^2; it wins on error per second.
PRESETS: dict[str, Accuracy] = {
    "preview": Accuracy("preview", dt_frac=0.9, dtype="float32", window=Window(1.0, 0.5),
                        steady_tol=0.02, sites_per_step=0.05, V_bound=0.05, start="steady",
                        steady_block_L=STEADY_BLOCK_L),
    "quick": Accuracy("quick", dt_frac=0.9, dtype="float64", window=Window(1.0, 0.5),
                      steady_tol=0.005, extrapolate=True, sites_per_step=0.2, V_bound=0.01,
                      start="steady", steady_block_L=STEADY_BLOCK_L),
    "standard": Accuracy("standard", dt_frac=0.5, dtype="float64", window=Window(),
                         steady_tol=0.003, extrapolate=True, sites_per_step=0.1,
                         V_bound=0.005, start="steady", steady_block_L=STEADY_BLOCK_L),
    "precise": Accuracy("precise", dt_frac=0.25, dtype="float64", window=Window(3.0, 1.5),
                        steady_tol=0.001, extrapolate=True, sites_per_step=0.05,
                        V_bound=0.001, start="steady"),
}


#: The initial states of a V point (starts.py builds them): the paper's, the steady
#: solver's travelling wave, the static equilibrium of the cracked strip.
START_NAMES = ("homogeneous", "steady", "relaxed")
StartName = Literal["homogeneous", "steady", "relaxed"]


def check_start(start: str) -> str:
    if start not in START_NAMES:
        raise ValueError(f"start must be one of {', '.join(START_NAMES)}, got {start!r}")
    return start


#: The preset names as a type (pydantic fields of scenes, sweep specs, live messages).
AccuracyName = Literal[tuple(PRESETS)]  # type: ignore[valid-type]


def get_accuracy(name: str) -> Accuracy:
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"accuracy must be one of {', '.join(PRESETS)}, got {name!r}") from None
