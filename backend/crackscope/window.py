"""The moving window of a run: columns kept behind and ahead of the tip (no numba here:
the accuracy presets and the command line load it without the kernels)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Window:
    """Moving window: columns kept behind and ahead of the tip, in units of L."""

    behind: float = 2.0   # measured: V moves < 1e-4 against the full strip (docs/accuracy.md)
    ahead: float = 1.0
    chunk: float = 0.25  # how far the tip moves before the window shifts

    def columns(self, p: RunParams) -> tuple[int, int, int]:
        c = lambda x: max(4, int(math.ceil(x * p.n)))  # noqa: E731
        return c(self.behind), c(self.ahead), c(self.chunk)
