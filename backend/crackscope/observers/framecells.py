"""The compiled part of the frame encoder: one pass over the shown columns.

``frame_cells`` fills a frame's three grids from the lattice (no temporaries, GIL
released): the quantised displacement at the sampled beads and, per cell, the largest
stretch- and shear-bond strain as a code (see ``frames``).  Cell ``(k, r)`` covers
columns ``c0 + k*sx … c0 + (k+1)*sx - 1`` (at most ``c1 - 1``) and bond rows
``rows[r] … rows[r+1] - 1`` (the last cell: ``rows[-1]`` to the top row).
"""

from __future__ import annotations

import numpy as np

from ..jit import jit

STRAIN_SCALE = 250  # code of a bond exactly at threshold
STRAIN_BROKEN = 255
U_CODES = 65535.0


@jit()
def _code(strain: float) -> int:
    if strain <= 0.0:
        return 0
    if strain >= 1.0:
        return STRAIN_SCALE
    return int(np.rint(strain * STRAIN_SCALE))


@jit()
def frame_cells(u, ws, wh, c0, c1, sx, rows, th, u_floor, quantise, ucode, uf, cs, ch):
    """Fill ``ucode`` (uint16, when ``quantise``) or ``uf`` (float32), ``cs`` and ``ch``
    (uint8), all (gx, gy); returns the displacement scale (0 when not quantised).

    ``u`` is the field without ghost columns (nc, n + 1); ``ws[c + 1, j]`` and
    ``wh[c + 2, j]`` are the stretch bond (c, j)-(c, j+1) and the shear bond
    (c, j)-(c+1, j); ``th`` is 1 / (eps_c d)."""
    nc, n1 = u.shape
    n = n1 - 1
    gx, gy = cs.shape
    umax = 0.0
    for k in range(gx):
        c = c0 + k * sx
        for r in range(gy):
            v = float(u[c, rows[r]])
            uf[k, r] = v
            if v > umax:
                umax = v
    scale = 0.0
    if quantise:
        scale = max(umax, u_floor, 1e-30) / U_CODES
        for k in range(gx):
            for r in range(gy):
                v = uf[k, r]
                ucode[k, r] = 0 if v <= 0.0 else int(np.rint(v / scale))
    for k in range(gx):
        ca = c0 + k * sx
        cb = min(ca + sx, c1)
        for r in range(gy):
            ja = rows[r]
            jb = rows[r + 1] if r + 1 < gy else n1
            s_max = 0
            h_max = 0
            for c in range(ca, cb):
                for j in range(ja, jb):
                    if j < n:
                        if ws[c + 1, j] > 0:
                            code = _code((float(u[c, j + 1]) - float(u[c, j])) * th)
                        else:
                            code = STRAIN_BROKEN
                        if code > s_max:
                            s_max = code
                    if c + 1 < nc:
                        if wh[c + 2, j] > 0:
                            code = _code(abs(float(u[c + 1, j]) - float(u[c, j])) * th)
                        else:
                            code = STRAIN_BROKEN
                        if code > h_max:
                            h_max = code
            cs[k, r] = s_max
            ch[k, r] = h_max
    return scale
