"""Plain-numpy twins of the compiled kernels: for tests and for the benchmark's
numpy-vectorised baseline.  Same layout and conventions as kernels.py."""

from __future__ import annotations

import numpy as np


def sweep_np(src, ws, wh, hc, th, *, shear=True, all_bonds=True, m_row=0):
    """One forward-Euler step and the per-column crossing flags of ``src``."""
    dst = src.copy()
    c = src[1:-1, 1:-1]
    sp = ws[1:-1, 1:-1] * (src[1:-1, 2:] - c)
    sm = ws[1:-1, :-2] * (src[1:-1, :-2] - c)
    hl = wh[1:-1, 1:-1] * (src[:-2, 1:-1] - c)
    hr = wh[2:, 1:-1] * (src[2:, 1:-1] - c)
    dst[1:-1, 1:-1] = c + hc * (sp + sm + hl + hr)
    flags = np.zeros(src.shape[0], dtype=np.int64)
    e_s = ws[:, :-1] * np.diff(src, axis=1)  # every stretch bond
    if all_bonds:
        hit = (e_s[1:-1] >= th).any(axis=1)
        if shear:
            hit |= (np.abs(hl) >= th).any(axis=1)
    else:
        hit = e_s[1:-1, m_row] >= th
    flags[1:-1] = hit
    return dst, flags


def earliest_np(prev, cur, ws, wh, th, *, shear=True, all_bonds=True, m_row=0):
    """(f, kind, I, j) of the earliest threshold crossing between prev and cur."""
    best = (2.0, -1, -1, -1)
    e1 = ws[:, :-1] * np.diff(cur, axis=1)
    e0 = np.diff(prev, axis=1)
    rows = range(e1.shape[1]) if all_bonds else [m_row]
    for I in range(1, cur.shape[0] - 1):
        for j in rows:
            if ws[I, j] > 0 and e1[I, j] >= th:
                f = _fraction(e0[I, j], e1[I, j], th)
                best = min(best, (f, 0, I, j))
        if shear and all_bonds:
            for j in range(1, cur.shape[1] - 1):
                hl = wh[I, j] * (cur[I - 1, j] - cur[I, j])
                if wh[I, j] > 0 and abs(hl) >= th:
                    f = _fraction(prev[I - 1, j] - prev[I, j], hl, th if hl > 0 else -th)
                    best = min(best, (f, 1, I, j))
    return best


def _fraction(e0, e1, th):
    if e1 == e0:
        return 0.0
    return min(max((th - e0) / (e1 - e0), 0.0), 1.0)
