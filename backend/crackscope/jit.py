"""The one place that sets numba's options for crackscope's kernels."""

from __future__ import annotations

import numba

# Reassociation lets LLVM vectorise the max-reductions of the threshold check;
# no-NaN / no-inf flags stay off so that non-finite states are still detected.
FASTMATH = {"reassoc", "contract", "arcp", "nsz"}


def jit(parallel: bool = False, inline: str = "never"):
    """njit with on-disk caching, GIL released, crackscope's fastmath set."""
    return numba.njit(cache=True, nogil=True, parallel=parallel, fastmath=FASTMATH,
                      inline=inline)
