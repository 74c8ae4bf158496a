"""Lattice state: plain arrays in the layout the kernels expect (see kernels.py)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kernels import CUR, FST_FIELDS, HPREV, PREV, TIP, TIME
from .params import RunParams

MASK = np.uint8  # intact-bond masks: 1 intact, 0 broken


@dataclass
class LatticeState:
    """Everything the compiled loop reads and writes, plus the window offset."""

    buf: np.ndarray      # (3, nc + 2, n + 1) displacements u: prev / cur / scratch
    vbuf: np.ndarray     # velocities, same shape with inertia, else (3, 1, 1)
    ws: np.ndarray       # stretch-bond intact masks (uint8: 1 intact, 0 broken)
    wh: np.ndarray       # shear-bond intact masks (uint8)
    ths: np.ndarray      # per-bond stretch thresholds with disorder, else (1, 1)
    thh: np.ndarray      # per-bond shear thresholds with disorder, else (1, 1)
    ist: np.ndarray      # int64 [cur, prev, tip, n_events, n_stretch, n_shear]
    fst: np.ndarray      # float64 [t, h_prev, tick counts of the compiled loop]
    flags: np.ndarray    # per-column crossing flags (scratch)
    col_offset: int      # global column of local column 0
    eps0: float          # current grip strain
    d: float

    @property
    def nc(self) -> int:
        return self.buf.shape[1] - 2

    @property
    def n(self) -> int:
        return self.buf.shape[2] - 1

    @property
    def u(self) -> np.ndarray:
        """Current displacements, (columns, rows), without the ghost columns."""
        return self.buf[self.ist[CUR], 1:-1, :]

    @property
    def t(self) -> float:
        return float(self.fst[TIME])

    @property
    def tip_count(self) -> int:
        """Number of consecutive broken crack-layer bonds from the left edge."""
        return int(self.ist[TIP]) - 1 + self.col_offset


def homogeneous_column(n: int, eps0: float, d: float, dtype) -> np.ndarray:
    return (eps0 * d * np.arange(n + 1)).astype(dtype)


def initial_state(p: RunParams, *, columns: int | None = None, dtype=np.float64,
                  inertia: bool = False, thresholds: tuple | None = None,
                  flaw: tuple[int, int] | None = None) -> LatticeState:
    """Homogeneous strain eps0 with the initial crack cut (docs/physics.md).

    ``columns`` lets a moving window hold fewer columns than the strip;
    ``flaw=(first, last)`` cuts the crack layer there instead of from 0 to a0/d
    (``flaw=(0, 0)`` gives the intact lattice).  ``thresholds`` are the
    per-bond (stretch, shear) thresholds of a disordered lattice.
    """
    nc = p.columns if columns is None else columns
    n, m = p.n, p.crack_row
    shapes = state_shapes(nc, n, inertia=inertia, disorder=False)
    col = homogeneous_column(n, p.eps0, p.d, dtype)
    buf = np.zeros(shapes["buf"], dtype=dtype)
    buf[:, 1:-1, :] = col
    vbuf = np.zeros(shapes["vbuf"], dtype=dtype)
    ws = np.zeros(shapes["ws"], dtype=MASK)
    ws[1:-1, :n] = 1
    wh = np.zeros(shapes["wh"], dtype=MASK)
    wh[2:-1, :] = 1
    first, last = (0, p.crack_cols) if flaw is None else flaw
    ws[1 + first:1 + min(last, nc), m] = 0
    tip = 1
    while tip <= nc and ws[tip, m] == 0:
        tip += 1
    ist = np.zeros(6, dtype=np.int64)
    ist[CUR], ist[PREV], ist[TIP] = 0, 1, tip
    fst = np.zeros(FST_FIELDS, dtype=np.float64)
    fst[TIME], fst[HPREV] = 0.0, 1.0
    if thresholds is None:
        ths = thh = np.zeros((1, 1), dtype=dtype)
    else:
        ths, thh = (np.asarray(a, dtype=dtype) for a in thresholds)
    return LatticeState(buf, vbuf, ws, wh, ths, thh, ist, fst,
                        np.zeros(shapes["flags"], dtype=np.int64), 0, p.eps0, p.d)


def state_shapes(nc: int, n: int, *, inertia: bool, disorder: bool) -> dict[str, tuple]:
    """Shapes of the arrays of a LatticeState of ``nc`` columns and ``n`` bond rows
    (``initial_state`` allocates from these; ``state_nbytes`` sizes them)."""
    grid = (nc + 2, n + 1)
    return {"buf": (3, *grid), "vbuf": (3, *grid) if inertia else (3, 1, 1),
            "ws": grid, "wh": grid, "ths": grid if disorder else (1, 1),
            "thh": grid if disorder else (1, 1), "flags": (nc + 2,)}


def state_nbytes(nc: int, n: int, dtype, *, inertia: bool, disorder: bool) -> int:
    """Bytes a LatticeState of ``nc`` columns and ``n`` bond rows holds."""
    size = np.dtype(dtype).itemsize
    total = 0
    for name, shape in state_shapes(nc, n, inertia=inertia, disorder=disorder).items():
        item = 8 if name == "flags" else 1 if name in ("ws", "wh") else size
        total += int(np.prod(shape, dtype=np.int64)) * item
    return total


def shift_window(s: LatticeState, shift: int, new_thresholds=None) -> None:
    """Drop ``shift`` columns on the left, append homogeneous ones on the right.

    The dropped columns are relaxed (behind the tip) and the appended ones are
    at homogeneous strain (far ahead), so free edges on both sides of the
    window are exact there.  ``new_thresholds`` gives the appended columns'
    (stretch, shear) thresholds with disorder.
    """
    nc, n = s.nc, s.n
    keep = nc - shift
    for a in (s.buf, s.vbuf) if s.vbuf.shape[1] > 1 else (s.buf,):
        a[:, 1:1 + keep] = a[:, 1 + shift:1 + nc]
        a[:, 1 + keep:1 + nc] = 0.0
    s.buf[:, 1 + keep:1 + nc, :] = homogeneous_column(n, s.eps0, s.d, s.buf.dtype)
    for w in (s.ws, s.wh):
        w[1:1 + keep] = w[1 + shift:1 + nc].copy()
    s.ws[1 + keep:1 + nc, :n] = 1
    s.wh[1 + keep:1 + nc, :] = 1
    s.wh[1, :] = 0  # the new left edge is free
    if s.ths.shape[0] > 1:
        for th, new in zip((s.ths, s.thh), new_thresholds):
            th[1:1 + keep] = th[1 + shift:1 + nc].copy()
            th[1 + keep:1 + nc] = new
    s.col_offset += shift
    s.ist[TIP] -= shift


def reaches_the_crack(s: LatticeState, col: int, row: int, kind: int, m: int) -> bool:
    """Whether the broken bond at local column ``col``, ``row`` (kind 0 stretch, 1
    shear) is joined to the crack by broken bonds: a path of broken bonds (a path of
    the dual lattice, cell to cell across broken sides) from it back to a cell of the
    crack layer (row ``m``) behind the tip.  A bond that broke alone, or a cluster of them (the weak bonds
    of a disordered lattice), is not."""
    nc, n, tip = s.nc, s.n, int(s.ist[TIP])
    ws, wh = s.ws, s.wh
    # cell (a, j): between bead columns a, a + 1 and rows j, j + 1
    start = [(col - 1, row), (col, row)] if kind == 0 else [(col - 1, row - 1), (col - 1, row)]
    todo = [c for c in start if 1 <= c[0] < nc and 0 <= c[1] < n]
    seen = set(todo)
    while todo:
        a, j = todo.pop()
        if j == m and a < tip:
            return True
        sides = ((ws[a, j], (a - 1, j)), (ws[a + 1, j], (a + 1, j)),
                 (wh[a + 1, j], (a, j - 1)), (wh[a + 1, j + 1], (a, j + 1)))
        for w, c in sides:
            if w == 0 and c not in seen and 1 <= c[0] < nc and 0 <= c[1] < n:
                seen.add(c)
                todo.append(c)
    return False


def set_grip_strain(s: LatticeState, eps0: float) -> None:
    """Jump the upper grip to strain eps0 (the lower grip stays at u = 0).

    Only the grip row moves: the bonds next to it take the whole jump at once.
    For a change of the applied strain that the lattice should follow, use
    ``rescale_strain``."""
    s.eps0 = float(eps0)
    s.buf[:, 1:-1, s.n] = eps0 * s.d * s.n


def rescale_strain(s: LatticeState, eps0: float) -> None:
    """Take a running lattice to applied strain eps0 by scaling its whole field.

    The dynamics are linear in u, so r*u(t) (r = eps0/old) solves them for grips
    at r*old with the same broken bonds: every bond's strain scales by r, and a
    bond pushed over threshold breaks in the next step, so the crack speeds up
    or slows down from there.  (Moving the grip rows alone would strain the
    bonds next to the grips by the whole jump and tear the lattice off them.)"""
    r = eps0 / s.eps0
    s.buf[:, 1:-1, :] *= r
    if s.vbuf.shape[1] > 1:
        s.vbuf[:, 1:-1, :] *= r
    set_grip_strain(s, eps0)  # exact grip rows, and the strain of appended columns


def elastic_energy(s: LatticeState, k: float) -> float:
    """U = k/2 * sum over intact bonds of elongation^2."""
    u = s.buf[s.ist[CUR]].astype(np.float64)
    ds = np.diff(u, axis=1)
    dh = u[1:] - u[:-1]
    return 0.5 * k * (float(np.sum(s.ws[:, :-1] * ds**2)) + float(np.sum(s.wh[1:] * dh**2)))
