"""Frames of the live explorer: the shown columns of the window, downsampled to the
client's canvas in device pixels, with a budget of cells in proportion to the canvas's
area (the compiled pass is ``framecells.frame_cells``).

Binary frame layout (little endian)::

    header   FRAME_HEADER (struct format below, FRAME_HEADER_SIZE = 56 bytes)
    u        displacement u at (column x0 + c*sx, rows[r]), column-major:
             quant 0: float32[gx*gy];  quant 1: uint16[gx*gy], u = code * u_scale
             (u lies in [0, eps0*n*d] between the grips, so 16 bits resolve
             eps0*L/65535, far below eps_c*d)
    rows     uint16[gy]      lattice rows sampled (always includes m and m+1)
    stretch  uint8[gx*gy]    max stretch-bond strain of the cell (rows[r]..rows[r+1]),
                             0..250 = 0..1 of eps_c, 255 = a broken bond in the cell,
                             254 = behind the simulated window (the lab view's stretch)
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
from .framecells import STRAIN_BROKEN, STRAIN_SCALE, U_CODES, frame_cells

FRAME_MAGIC = b"CSF1"
#: magic, seq, t, eps0, x0, tip, win0, win_nc, gx, gy, sx, sy, n, m, flags, quant, u_scale
FRAME_HEADER = struct.Struct("<4sIdfiiiiHHHHHHHHf")
FRAME_HEADER_SIZE = FRAME_HEADER.size
QUANT_FLOAT32, QUANT_UINT16 = 0, 1
STRAIN_OUTSIDE = 254  # the code of a cell behind the simulated window: no longer simulated
FLAG_PAUSED, FLAG_ARRESTED = 1, 2


#: device pixels of canvas per frame cell, at least, unless a viewport asks for fewer: a
#: frame's cells are within its canvas's area / PX_PER_CELL (a 922 x 448 canvas still gets
#: 240 x 201 cells, a 375 x 354 phone fewer)
PX_PER_CELL = 8
#: the most cells of any frame (about 4 MB encoded), whatever canvas it asks for
MAX_FRAME_CELLS = 1 << 20


class Viewport(BaseModel):
    """What the client draws, in device pixels: the frame is downsampled to at most this."""

    model_config = ConfigDict(extra="forbid")
    width: int = Field(800, ge=8, le=8192, description="device pixels across")
    height: int = Field(400, ge=8, le=8192, description="device pixels down")
    mode: Literal["lab", "tip", "window"] = Field("tip", description=(
        "lab: a still stretch of material the tip crosses (re-centred in jumps); "
        "tip: follow the tip; window: the whole simulated window"))
    span: int = Field(240, ge=8, le=100_000, description="columns shown (lab and tip views)")
    cell_px: int = Field(PX_PER_CELL, ge=1, le=64, description=(
        "device pixels of canvas per frame cell, at least: 1 for a picture as fine as the "
        "canvas (presenter mode); the default keeps frames small"))


#: the canvas sizes (device pixels, across and down) frames of a shared session are made for
SIZE_STEPS = tuple(sorted({8 << k for k in range(11)} | {12 << k for k in range(10)}))


def size_bucket(width: int, height: int) -> tuple[int, int]:
    """The smallest size step that covers a canvas of ``width`` x ``height`` device pixels
    (a bucket's frame has at least the cells that canvas's own frame would have, and at most
    1.5 times its columns and rows)."""
    def up(x: int) -> int:
        return min([s for s in SIZE_STEPS if s >= x] or [SIZE_STEPS[-1]])
    return up(width), up(height)


#: the lab view's tip enters its stretch at LAB_LEFT of its width and leaves at LAB_RIGHT
LAB_LEFT, LAB_RIGHT = 0.05, 0.95


class LabWindow:
    """The still stretch of the lab view, in global columns: ``span`` of them.  It stays
    put while the tip crosses it from ``LAB_LEFT`` to ``LAB_RIGHT`` of its width and then
    jumps (the tip back to ``LAB_LEFT``), so each jump is 0.9 of its width, however
    little of it the simulated window holds: its columns ahead of the window are shown as
    the window will take them in (homogeneous strain ε0, ``lattice.shift_window``), those
    behind it as no longer simulated (``outside_cells``)."""

    def __init__(self) -> None:
        self.c0: int | None = None
        self.cols = 0
        self.jumps = 0

    def columns(self, tip: int, span: int) -> tuple[int, int]:
        c0, cols = self.c0, self.cols
        if c0 is not None and cols == span and c0 <= tip <= c0 + LAB_RIGHT * cols:
            return c0, cols
        cols = max(8, span)
        c0_new = round(tip - LAB_LEFT * cols)
        self.jumps += self.c0 is not None and c0_new != self.c0
        self.c0, self.cols = c0_new, cols
        return c0_new, cols


def grid_caps(cols: int, rows: int, vp: Viewport) -> tuple[int, int]:
    """The most frame columns and rows for ``cols`` x ``rows`` shown beads on ``vp``: each
    capped by the canvas's device pixels, both shrunk alike to the budget of
    ``vp.width * vp.height / vp.cell_px`` cells (at most ``MAX_FRAME_CELLS``)."""
    gx, gy = min(cols, vp.width), min(rows, max(1, vp.height - 4))
    budget = min(vp.width * vp.height / vp.cell_px, MAX_FRAME_CELLS)
    shrink = min(1.0, math.sqrt(budget / (gx * gy)))
    return max(8, int(gx * shrink)), max(4, int(gy * shrink))


def _sample_rows(n: int, m: int, max_rows: int) -> np.ndarray:
    sy = max(1, math.ceil((n + 1) / max_rows))
    rows = set(range(m, -1, -sy)) | set(range(m + 1, n + 1, sy)) | {0, n}
    return np.array(sorted(rows), dtype=np.intp)


def shown_columns(sim: Simulation, vp: Viewport, lab: LabWindow | None = None
                  ) -> tuple[int, int]:
    """The window's local columns [c0, c1) a frame for ``vp`` covers (the lab view's may
    reach past the window on either side)."""
    s = sim.state
    nc = s.u.shape[0]
    tip_local = int(s.ist[K.TIP]) - 1
    if vp.mode == "tip":
        span = min(vp.span, nc)
        c0 = min(max(tip_local - int(0.6 * span), 0), nc - span)
        return c0, c0 + span
    if vp.mode == "lab":
        lab = lab if lab is not None else LabWindow()
        g0, cols = lab.columns(tip_local + s.col_offset, vp.span)
        return g0 - s.col_offset, g0 - s.col_offset + cols
    return 0, nc


def outside_cells(rows: np.ndarray, eps0: float, d: float, th: float, *,
                  behind: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One frame column (u, stretch and shear codes at ``rows``) of the strip outside the
    window: ahead of it as the window takes its columns in (homogeneous at ``eps0``),
    behind it ``STRAIN_OUTSIDE`` (no longer simulated; its beads evenly spread)."""
    u = eps0 * d * rows.astype(np.float64)
    if behind:
        full = np.full(len(rows), STRAIN_OUTSIDE, np.uint8)
        return u, full, full.copy()
    cs = np.full(len(rows), min(STRAIN_SCALE, int(np.rint(eps0 * d * th * STRAIN_SCALE))), np.uint8)
    cs[-1] = 0  # the last cell holds the top row's beads only
    return u, cs, np.zeros(len(rows), np.uint8)


def encode_frame(sim: Simulation, vp: Viewport, *, seq: int, flags: int = 0,
                 quant: int = QUANT_UINT16, lab: LabWindow | None = None) -> bytes:
    """The shown columns of the window, downsampled to at most the viewport (see the
    module doc); ``lab`` holds the lab view's stretch from frame to frame."""
    s, p = sim.state, sim.p
    u = s.u
    n1 = u.shape[1]
    n, m = n1 - 1, p.crack_row
    c0, c1 = shown_columns(sim, vp, lab)
    max_cols, max_rows = grid_caps(c1 - c0, n1, vp)
    sx = max(1, math.ceil((c1 - c0) / max_cols))
    rows = _sample_rows(n, m, max_rows)
    gx, gy = math.ceil((c1 - c0) / sx), len(rows)
    ucode = np.empty((gx, gy), "<u2")
    uf = np.empty((gx, gy), "<f4")
    cs = np.empty((gx, gy), np.uint8)
    ch = np.empty((gx, gy), np.uint8)
    th, u_floor, quantise = 1.0 / (p.eps_c * p.d), s.eps0 * n * p.d, quant == QUANT_UINT16
    # cells [ka, kb) start inside the window; the lab view's others lie outside it
    nc = u.shape[0]
    ka = min(gx, max(0, -(c0 // sx)))
    kb = max(ka, min(gx, -((c0 - nc) // sx)))
    u_scale = u_floor / U_CODES if quantise else 0.0
    if kb > ka:
        u_scale = frame_cells(u, s.ws, s.wh, c0 + ka * sx, min(c1, nc), sx, rows, th, u_floor,
                              quantise, ucode[ka:kb], uf[ka:kb], cs[ka:kb], ch[ka:kb])
    for part, behind in ((slice(0, ka), True), (slice(kb, gx), False)):
        if part.stop > part.start:
            ou, ocs, och = outside_cells(rows, s.eps0, p.d, th, behind=behind)
            uf[part], cs[part], ch[part] = ou, ocs, och
            if quantise:
                ucode[part] = np.rint(ou / max(u_scale, 1e-300))
    header = FRAME_HEADER.pack(
        FRAME_MAGIC, seq & 0xFFFFFFFF, s.t, s.eps0, c0 + s.col_offset, sim.tip_count,
        s.col_offset, u.shape[0], gx, gy, sx, int(np.max(np.diff(rows))) if gy > 1 else 1,
        n, m, flags, quant, u_scale)
    ub = ucode if quant == QUANT_UINT16 else uf
    return b"".join((header, ub.tobytes(), rows.astype("<u2").tobytes(), cs.tobytes(),
                     ch.tobytes()))


def encode_frames(sim: Simulation, vp: Viewport, sizes, *, seq: int, flags: int = 0,
                  lab: LabWindow | None = None) -> tuple[bytes, dict[tuple[int, int], bytes]]:
    """The frame for ``vp`` and the same instant for each size bucket in ``sizes`` (the
    viewers of a shared session, at the default cell budget however fine the presenter's
    own): encoded once per bucket, ``vp``'s own reused for its."""
    own = encode_frame(sim, vp, seq=seq, flags=flags, lab=lab)
    own_size = size_bucket(vp.width, vp.height) if vp.cell_px == PX_PER_CELL else None
    return own, {size: own if size == own_size else encode_frame(
        sim, vp.model_copy(update={"width": size[0], "height": size[1], "cell_px": PX_PER_CELL}),
        seq=seq, flags=flags, lab=lab) for size in sizes}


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
