"""Accuracy presets: each a documented choice of step, precision, window and
steadiness tolerance.  The numbers come from ``crackscope accuracy`` (see the
README, "What accuracy costs")."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from .stepper import Window


@dataclass(frozen=True)
class Accuracy:
    name: str
    dt_frac: float            # step as a fraction of the Euler limit eta/(4k)
    dtype: str                # "float64" or "float32"
    window: Window | None     # moving window, or None for the full strip
    steady_tol: float | None  # stop once V is stable to this (relative); None: run to the edge
    extrapolate: bool = False  # run at dt and dt/2, report V* = 2 V(dt/2) - V(dt)

    @property
    def np_dtype(self):
        return np.dtype(self.dtype)

    def with_(self, **changes) -> "Accuracy":
        return replace(self, **changes)


#: Forward Euler's error in V is first order in dt and large (1.5 % at eps0 = 0.2 and
#: 3.5 % at 0.3 for dt_frac = 0.5), while the Richardson pair (0.5, 0.25) is within
#: 2e-5 and 0.23 % for 1.5x the cost of the finer run alone: the extrapolation wins
#: on error per second (docs/accuracy.md has the table).
PRESETS: dict[str, Accuracy] = {
    "preview": Accuracy("preview", dt_frac=0.9, dtype="float32", window=Window(1.0, 0.5),
                        steady_tol=0.02),
    "standard": Accuracy("standard", dt_frac=0.5, dtype="float64", window=Window(),
                         steady_tol=0.003, extrapolate=True),
    "precise": Accuracy("precise", dt_frac=0.25, dtype="float64", window=Window(3.0, 1.5),
                        steady_tol=0.001, extrapolate=True),
}


#: The preset names as a type (pydantic fields of scenes, sweep specs, live messages).
AccuracyName = Literal[tuple(PRESETS)]  # type: ignore[valid-type]


def get_accuracy(name: str) -> Accuracy:
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"accuracy must be one of {', '.join(PRESETS)}, got {name!r}") from None
