"""The grid solver of the travelling-wave equation (docs/steady.md): s on a
sub-lattice grid h = 1/M, first-order upwind advection, truncated ``behind``/
``ahead`` lattice spacings, one sparse LU per M, Richardson over M, 2M, 4M.
It gives the whole field, so it checks admissibility; its LU factors fill the
band of rows x M grid points, which :func:`grid_bytes` estimates.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from .wiener_hopf import crack_halves

#: Bytes per stored LU entry (8-byte value, 4-byte index), and
#: LU entries per unknown and band point: nnz(L + U) <= 1.5 N rows M, measured
#: for L/d = 11 ... 101, M = 4 ... 16 (docs/steady.md).
LU_BYTES_PER_ENTRY = 12
LU_FILL = 1.5


def grid_rows(n: int) -> int:
    return (n - 1) // 2 if n % 2 else n - 1


def grid_unknowns(n: int, M: int, behind: float, ahead: float) -> int:
    return grid_rows(n) * (int(round((behind + ahead) * M)) + 1)


def grid_bytes(n: int, M: int, behind: float, ahead: float) -> float:
    """Memory of the LU factors of one solve at M (the band fills)."""
    return LU_BYTES_PER_ENTRY * LU_FILL * grid_unknowns(n, M, behind, ahead) * grid_rows(n) * M


@dataclass
class GridSolution:
    """One sparse solve at one M."""

    M: int
    S: float
    unknowns: int
    crack_ahead_ratio: float     # max crack-layer elongation at s > 0 / S
    stretch_ratio: float         # max other stretch-bond elongation / S
    shear_ratio: float           # max |shear elongation| / S
    wall_s: float
    s: np.ndarray | None = field(default=None, repr=False)
    f: np.ndarray | None = field(default=None, repr=False)   # (rows 0..n, grid)


def solve_grid(c: float, n: int, M: int, behind: float, ahead: float,
               keep_field: bool = False, symmetric: bool | None = None) -> GridSolution:
    """Sparse solve of the upwind sub-lattice equations at h = 1/M.

    ``behind``/``ahead`` in lattice spacings.  Beyond ``ahead`` the field is
    homogeneous (f_j = j); beyond ``behind`` it is extrapolated with zero
    gradient (an outflow boundary: the material leaves the domain there).
    ``symmetric`` (default: odd n) uses f_{n-j} = n - f_j about the crack
    layer, which holds only for odd n, where the layer is the middle one.
    """
    t0 = time.perf_counter()
    lo, hi = crack_halves(n)
    m = lo
    if symmetric is None:
        symmetric = n % 2 == 1
    if symmetric and n % 2 == 0:
        raise ValueError("the antisymmetric reduction needs odd L/d")
    KB, KA = int(round(behind * M)), int(round(ahead * M))
    nk = KB + KA + 1
    s = (np.arange(nk) - KB) / M
    rows = np.arange(1, m + 1) if symmetric else np.arange(1, n)
    nr = rows.size
    h = 1.0 / M
    idx = lambda kk, jj: kk * nr + (jj - 1)  # noqa: E731
    K, J = np.meshgrid(np.arange(nk), rows, indexing="ij")
    K, J = K.ravel(), J.ravel()
    me = idx(K, J)
    N = nk * nr
    diag = np.zeros(N)
    rhs = np.zeros(N)
    Is, Js, Vs = [], [], []

    def couple(sel, kk, jj, coef):
        Is.append(me[sel]); Js.append(idx(kk, jj)); Vs.append(-coef)  # noqa: E702

    crack_w = (s[K] >= 0).astype(float)       # the crack bond is intact at s >= 0
    # vertical bonds
    below_w = np.where(J - 1 == m, crack_w, 1.0)
    above_w = np.where(J == m, crack_w, 1.0)
    diag += below_w + above_w
    sel = J - 1 >= 1
    couple(sel, K[sel], J[sel] - 1, below_w[sel])
    if symmetric:
        # f_{m+1} = n - f_m: the crack bond pulls row m with w (n - 2 f_m)
        face = J == m
        diag[face] += above_w[face]
        rhs[face] += above_w[face] * n
        sel = (J + 1 <= n - 1) & ~face
    else:
        sel = J + 1 <= n - 1
    couple(sel, K[sel], J[sel] + 1, above_w[sel])
    top = J + 1 == n
    rhs[top] += above_w[top] * n
    # horizontal (shear) bonds at s +- 1
    diag += 2.0
    kp = K + M
    inside = kp < nk
    couple(inside, kp[inside], J[inside], np.ones(inside.sum()))
    rhs[~inside] += J[~inside]                 # homogeneous ahead
    km = np.maximum(K - M, 0)                  # zero-gradient behind
    couple(np.ones(N, bool), km, J, np.ones(N))
    # upwind advection c (f(s+h) - f(s)) / h
    a = c / h
    diag += a
    kp = K + 1
    inside = kp < nk
    couple(inside, kp[inside], J[inside], np.full(inside.sum(), a))
    rhs[~inside] += a * J[~inside]
    Is.append(me); Js.append(me); Vs.append(diag)  # noqa: E702
    import scipy.sparse as sp  # only the grid solver needs scipy (a run's start does not)
    import scipy.sparse.linalg as spla

    A = sp.csc_matrix((np.concatenate(Vs), (np.concatenate(Is), np.concatenate(Js))),
                      shape=(N, N))
    x = spla.splu(A, permc_spec="MMD_AT_PLUS_A").solve(rhs)
    f = np.empty((n + 1, nk))
    f[0] = 0.0
    f[n] = n
    X = x.reshape(nk, nr).T
    if symmetric:
        f[1:m + 1] = X
        f[m + 1:n] = n - X[::-1]
    else:
        f[1:n] = X
    i0 = KB
    e_crack = f[m + 1] - f[m]
    S = float(e_crack[i0])
    ahead_ratio = float(np.max(e_crack[i0 + 1:])) / S
    others = np.delete(np.diff(f, axis=0), m, axis=0)
    stretch_ratio = float(np.max(others)) / S
    shear_ratio = float(np.max(np.abs(f[:, M:] - f[:, :-M]))) / S
    return GridSolution(M, S, N, ahead_ratio, stretch_ratio, shear_ratio,
                        time.perf_counter() - t0,
                        s if keep_field else None, f if keep_field else None)


def richardson(values: list[float], order: int = 1) -> tuple[float, float]:
    """Extrapolate S(h) at h, h/2, h/4.. to h = 0 assuming S = S0 + a h + b h^2 + ...

    Returns (extrapolated value, observed order from the last three values).
    """
    tab = list(values)
    p = order
    while len(tab) > 1:
        tab = [(2**p * b - a) / (2**p - 1) for a, b in zip(tab, tab[1:])]
        p += 1
    obs = math.nan
    if len(values) >= 3:
        d1, d2 = values[-3] - values[-2], values[-2] - values[-1]
        if d2 != 0 and d1 / d2 > 0:
            obs = math.log2(d1 / d2)
    return tab[0], obs
