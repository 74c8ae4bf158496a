"""Frames of the live explorer: the window's field downsampled to the viewport.

Binary frame layout (little endian)::

    header   FRAME_HEADER (struct format below, FRAME_HEADER_SIZE = 56 bytes)
    u        displacement u at (column x0 + c*sx, rows[r]), column-major:
             quant 0: float32[gx*gy];  quant 1: uint16[gx*gy], u = code * u_scale
             (u lies in [0, eps0*n*d] between the grips, so 16 bits resolve
             eps0*L/65535, far below eps_c*d)
    rows     uint16[gy]      lattice rows sampled (always includes m and m+1)
    stretch  uint8[gx*gy]    max stretch-bond strain of the cell (rows[r]..rows[r+1]),
                             0..250 = 0..1 of eps_c, 255 = a broken bond in the cell
    shear    uint8[gx*gy]    max |shear-bond strain| of the cell (columns c..c+1), same code

Columns are global (``x0``: global column of grid column 0; the live window
starts at ``win0`` and holds ``win_nc`` columns); ``tip`` is the global tip count
(``x_tip / d``).  The front end's ``protocol.js`` decodes the same layout.
"""

from __future__ import annotations

import math
import struct
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from .. import kernels as K
from ..stepper import Simulation

FRAME_MAGIC = b"CSF1"
#: magic, seq, t, eps0, x0, tip, win0, win_nc, gx, gy, sx, sy, n, m, flags, quant, u_scale
FRAME_HEADER = struct.Struct("<4sIdfiiiiHHHHHHHHf")
FRAME_HEADER_SIZE = FRAME_HEADER.size
QUANT_FLOAT32, QUANT_UINT16 = 0, 1
FLAG_PAUSED, FLAG_ARRESTED = 1, 2
STRAIN_SCALE = 250  # code of a bond exactly at threshold
STRAIN_BROKEN = 255


class Viewport(BaseModel):
    """What the client draws: the frame is downsampled to at most this."""

    model_config = ConfigDict(extra="forbid")
    width: int = Field(800, ge=8, le=8192, description="pixels across")
    height: int = Field(400, ge=8, le=8192, description="pixels down")
    mode: Literal["tip", "window"] = Field("tip", description="follow the tip or show the window")
    span: int = Field(240, ge=8, le=100_000, description="columns shown in the tip view")


def _sample_rows(n: int, m: int, height: int) -> np.ndarray:
    sy = max(1, math.ceil((n + 1) / max(1, height - 4)))
    rows = set(range(m, -1, -sy)) | set(range(m + 1, n + 1, sy)) | {0, n}
    return np.array(sorted(rows), dtype=np.intp)


def encode_frame(sim: Simulation, vp: Viewport, *, seq: int, flags: int = 0,
                 quant: int = QUANT_UINT16) -> bytes:
    """The window's field, downsampled to at most the viewport (see schemas)."""
    s, p = sim.state, sim.p
    u = s.u
    nc, n1 = u.shape
    n, m = n1 - 1, p.crack_row
    tip_local = int(s.ist[K.TIP]) - 1
    if vp.mode == "tip":
        span = min(vp.span, nc)
        c0 = min(max(tip_local - int(0.6 * span), 0), nc - span)
        c1 = c0 + span
    else:
        c0, c1 = 0, nc
    sx = max(1, math.ceil((c1 - c0) / vp.width))
    rows = _sample_rows(n, m, vp.height)
    cols = np.arange(c0, c1, sx)
    gx, gy = len(cols), len(rows)
    th = 1.0 / (p.eps_c * p.d)
    ug = np.ascontiguousarray(u[c0:c1:sx][:, rows], dtype=np.float32)
    if quant == QUANT_UINT16:
        u_scale = max(float(np.max(ug)), s.eps0 * n * p.d, 1e-30) / 65535.0
        ub = np.rint(np.clip(ug, 0.0, None) / u_scale).astype("<u2").tobytes()
    else:
        u_scale, ub = 0.0, ug.astype("<f4").tobytes()

    ur = u[c0:c1]
    # stretch bonds (c, j)-(c, j+1), j < n: intact where ws[c + 1, j] > 0
    es = (ur[:, 1:] - ur[:, :-1]) * th
    ws = s.ws[1 + c0:1 + c1, :n]
    cs = np.where(ws > 0, np.rint(np.clip(es, 0.0, 1.0) * STRAIN_SCALE), STRAIN_BROKEN)
    cs = np.concatenate([cs, np.zeros((c1 - c0, 1))], axis=1).astype(np.uint8)
    # shear bonds (c, j)-(c + 1, j): intact where wh[c + 2, j] > 0
    hi = min(c1 + 1, nc)
    eh = (u[c0 + 1:hi] - u[c0:hi - 1]) * th
    wh = s.wh[2 + c0:1 + hi]
    ch = np.where(wh > 0, np.rint(np.clip(np.abs(eh), 0.0, 1.0) * STRAIN_SCALE),
                  STRAIN_BROKEN).astype(np.uint8)
    if ch.shape[0] < c1 - c0:
        ch = np.concatenate([ch, np.zeros((c1 - c0 - ch.shape[0], n1), np.uint8)])
    starts = np.arange(0, c1 - c0, sx)
    cs = np.maximum.reduceat(np.maximum.reduceat(cs, starts, axis=0), rows, axis=1)
    ch = np.maximum.reduceat(np.maximum.reduceat(ch, starts, axis=0), rows, axis=1)
    header = FRAME_HEADER.pack(
        FRAME_MAGIC, seq & 0xFFFFFFFF, s.t, s.eps0, c0 + s.col_offset, sim.tip_count,
        s.col_offset, nc, gx, gy, sx, int(np.max(np.diff(rows))) if gy > 1 else 1,
        n, m, flags, quant, u_scale)
    return b"".join((header, ub, rows.astype("<u2").tobytes(), cs.tobytes(), ch.tobytes()))


def decode_frame(data: bytes) -> dict:
    """The inverse of ``encode_frame`` (tests and the live benchmark)."""
    h = FRAME_HEADER.unpack_from(data)
    keys = ("magic", "seq", "t", "eps0", "x0", "tip", "win0", "win_nc", "gx", "gy",
            "sx", "sy", "n", "m", "flags", "quant", "u_scale")
    out = dict(zip(keys, h))
    gx, gy = out["gx"], out["gy"]
    o = FRAME_HEADER_SIZE
    if out["quant"] == QUANT_UINT16:
        out["u"] = (np.frombuffer(data, "<u2", gx * gy, o).astype(np.float64)
                    * out["u_scale"]).reshape(gx, gy)
        o += 2 * gx * gy
    else:
        out["u"] = np.frombuffer(data, "<f4", gx * gy, o).reshape(gx, gy)
        o += 4 * gx * gy
    out["rows"] = np.frombuffer(data, "<u2", gy, o)
    o += 2 * gy
    out["stretch"] = np.frombuffer(data, np.uint8, gx * gy, o).reshape(gx, gy)
    o += gx * gy
    out["shear"] = np.frombuffer(data, np.uint8, gx * gy, o).reshape(gx, gy)
    return out
