"""The one place that sets numba's options for crackscope's kernels."""

from __future__ import annotations

import os

# OpenMP threads that spin while they wait starve each other when the machine has
# more runnable threads than cores (a server with several live runs, a sweep
# beside the explorer): measured 4e7 bead-updates/s spinning against 7.5e8 with a
# short spin, under load.  Spin briefly, then sleep; set before numba loads OpenMP.
os.environ.setdefault("GOMP_SPINCOUNT", "1000")

import numba  # noqa: E402

# Reassociation lets LLVM vectorise floating-point sums (the energy terms);
# no-NaN / no-inf flags stay off so that non-finite states are still detected.
FASTMATH = {"reassoc", "contract", "arcp", "nsz"}


def jit(parallel: bool = False, inline: str = "never", exact_order: bool = False):
    """njit with on-disk caching, GIL released, crackscope's fastmath set.

    ``exact_order`` drops reassociation: each bead's update is then evaluated
    as written whichever loop computes it, so the sweep's specialised loops
    agree bit for bit (the count of crossings needs no reordering to vectorise).
    """
    fastmath = FASTMATH - {"reassoc"} if exact_order else FASTMATH
    return numba.njit(cache=True, nogil=True, parallel=parallel, fastmath=fastmath,
                      inline=inline)
