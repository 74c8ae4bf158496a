"""Static tip stress: mechanical equilibrium of the lattice with its initial crack.

The lattice of docs/physics.md (fixed grips, free left/right edges, crack-layer
stretch bonds cut in columns ``0 .. a0/d - 1``) is solved for equilibrium
(no breaking) by one sparse direct solve of its graph Laplacian.  The tip
stress ``sigma_M`` is the largest stretch-bond stress ``E * elongation / d``;
the paper's Eq. 7 is ``sigma_M / sigma0 = k2 (L/d)^(1/2)`` with ``k2 = 0.64``
and its lower bound (Sec. 4.3) is ``G/G0 > (sigma0/sigma_M)^2``.

``semi_infinite_tip_strain(n)`` gives the same number exactly for a
semi-infinite crack in an infinitely long strip (a discrete Wiener-Hopf
factorisation, see docs/steady.md); the finite lattice converges to it
exponentially in ``a0/L`` and ``(W - a0)/L``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .params import RunParams, check_beads
from .wiener_hopf import chain_compliance, crack_halves, static_tip_strain  # noqa: F401


@dataclass(frozen=True)
class StaticResult:
    sigma_M_over_sigma0: float   # largest stretch-bond stress / (E eps0)
    k2: float                    # (sigma_M/sigma0) / (L/d)^(1/2)
    L_over_d: int
    wall_s: float
    column: int = -1             # column of the most stressed bond
    row: int = -1                # its lower row


def _equilibrium(n: int, nc: int, m: int, cut: tuple[int, int], eps0d: float) -> np.ndarray:
    """Equilibrium u (nc columns x n+1 rows) with crack-layer bonds cut in [cut)."""
    rows = n - 1                      # unknown rows 1..n-1
    idx = lambda i, j: i * rows + (j - 1)  # noqa: E731
    N = nc * rows
    ws = np.ones((nc, n))             # stretch bond (i,j)-(i,j+1), j = 0..n-1
    ws[cut[0]:cut[1], m] = 0.0
    top = eps0d * n
    I, J, V = [], [], []
    diag = np.zeros(N)
    rhs = np.zeros(N)
    ii, jj = np.meshgrid(np.arange(nc), np.arange(1, n), indexing="ij")
    me = idx(ii, jj).ravel()
    # stretch bonds: below (j-1, j) and above (j, j+1)
    for dj, wsel in ((-1, ws[:, 0:n - 1]), (+1, ws[:, 1:n])):
        w = wsel.ravel()
        diag += w
        nb = jj.ravel() + dj
        inner = (nb >= 1) & (nb <= n - 1)
        I.append(me[inner]); J.append(idx(ii.ravel()[inner], nb[inner])); V.append(-w[inner])
        if dj > 0:
            at_top = nb == n
            rhs[me[at_top]] += w[at_top] * top
    # shear bonds (i,j)-(i+1,j): free edges simply lack one
    for di in (-1, +1):
        nbi = ii.ravel() + di
        ok = (nbi >= 0) & (nbi < nc)
        diag[me[ok]] += 1.0
        I.append(me[ok]); J.append(idx(nbi[ok], jj.ravel()[ok])); V.append(-np.ones(ok.sum()))
    I.append(me); J.append(me); V.append(diag)
    A = sp.csc_matrix((np.concatenate(V), (np.concatenate(I), np.concatenate(J))), shape=(N, N))
    x = spla.spsolve(A, rhs)
    u = np.empty((nc, n + 1))
    u[:, 0] = 0.0
    u[:, n] = top
    u[:, 1:n] = x.reshape(nc, rows)
    return u, ws


def static_field(p: RunParams, eps0: float | None = None):
    """(u, ws): the equilibrium displacements (columns x rows) and stretch weights."""
    e = p.eps0 if eps0 is None else eps0
    check_beads(p.beads, "lattice", p.max_beads)  # the whole strip is solved
    return _equilibrium(p.n, p.columns, p.crack_row, (0, p.crack_cols), e * p.d)


def static_tip_stress(p: RunParams) -> StaticResult:
    """sigma_M / sigma0 of the initial crack of ``p`` in equilibrium."""
    t0 = time.perf_counter()
    u, ws = static_field(p)
    elong = np.diff(u, axis=1) * ws                  # (columns, n) stretch elongations
    flat = int(np.argmax(elong))
    col, row = divmod(flat, p.n)
    ratio = float(elong.flat[flat] / (p.eps0 * p.d))  # (E elong/d) / (E eps0)
    return StaticResult(ratio, ratio / math.sqrt(p.n), p.n,
                        time.perf_counter() - t0, col, row)


def static_threshold(p: RunParams) -> float:
    """The paper's lower bound (sigma0/sigma_M)^2 in G/G0 for this lattice."""
    return static_tip_stress(p).sigma_M_over_sigma0 ** -2


# -- exact semi-infinite value (wiener_hopf.py) ------------------------------
def semi_infinite_tip_strain(n: int) -> float:
    """Exact sigma_M/sigma0 of a semi-infinite crack in an infinite strip of n rows.

    Discrete Wiener-Hopf: with K(theta) = 1 + C_lo + C_hi (the crack bond and
    the two half strips in series, theta the wavenumber along the strip),
    S = sqrt(n / GM), GM = exp(<log K>) the geometric mean over theta.
    """
    return static_tip_strain(int(n))
