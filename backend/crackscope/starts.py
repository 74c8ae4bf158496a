"""Initial states: the paper's homogeneous strain, or a field close to the steady crack.

``homogeneous`` is the paper's start (docs/physics.md) (``u = eps0 j d``, then the crack cut): the crack
must first build its stress field, a transient of up to a strip relaxation time for a
slow crack.  ``steady`` starts from the travelling wave of the steady solver at the
speed V it predicts for this eps0 (the exact Wiener-Hopf root), sampled at the lattice
sites with the tip bond at threshold; ``relaxed`` is the static equilibrium of the
cracked lattice (the travelling wave at V = 0), which is also what ``steady`` takes at
and below the lower bound, where no steady crack exists.  Neither start changes the
dynamics or the stop rules: V is still measured by the time stepper (docs/accuracy.md,
"Starts").

The field solves the travelling-wave equation of docs/steady.md on the lattice itself
(the window's or strip's columns, free left and right edges, first-order upwind
advection at one grid point per site).  The crack layer splits the lattice into two
uniform half strips, each separable: in the eigenmodes of its vertical chain, a mode is
a tridiagonal problem along the strip.  The intact crack-layer bonds couple the halves;
their forces solve one dense system (one unknown per intact bond), built from the
half strips' face responses.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .accuracy import START_NAMES, StartName, check_start  # noqa: F401 (re-exported)
from .jit import jit
from .params import RunParams
from .steady import steady_for_G
from .wiener_hopf import Quadrature

#: The steady solver's root is wanted to this relative tolerance only: the start
#: needs to be close to the steady crack, and V is measured by the time stepper.
ROOT_RTOL = 1e-6
#: The quadrature of the start's speed: c within 2e-7 of the default quadrature's from
#: eps0 = 0.05 to 0.349 at L/d = 200 (measured), at a sixth of its cost (the first root
#: of a process fills the quadrature's cache for its L/d: 1.8 s under load by default).
START_QUADRATURE = Quadrature(periods=8, order=6, x_panel=1.0, ratio=1.8)
#: The bond forces of the start are solved to this relative residual, in Krylov spaces of
#: at most this many vectors.
GMRES_RTOL = 1e-10
KRYLOV = 200


@dataclass(frozen=True)
class StartField:
    """A start's displacements (columns x rows, physical units) and what it was made of."""

    u: np.ndarray
    c: float          # the speed V eta/(k d) of the travelling wave (0: static equilibrium)
    V: float          # the steady solver's V for this eps0 (0 at or below the lower bound)
    tip_strain: float  # strain of the tip bond at the start, / eps_c


@functools.lru_cache(maxsize=16)
def steady_speed(p: RunParams) -> tuple[float, float]:
    """(c, V) of the steady crack at ``p.eps0``: the exact solver's root; (0, 0) at
    or below the lower bound; inf at and above eps_c."""
    r = steady_for_G(p, p.G_over_G0, rtol=ROOT_RTOL, q=START_QUADRATURE)
    return float(r.c), float(r.V)


def field_bytes(nc: int, n: int) -> int:
    """Bytes ``start_field`` holds at most on ``nc`` columns and ``n`` bond rows (float64):
    the half strips' chain modes (n^2 / 2 at most) and Thomas factors (3 per mode and
    column), the Krylov basis, the field, its halves and their scaled copy."""
    return 8 * (n * n + 3 * n * nc + (KRYLOV + 1) * nc + 3 * (n + 1) * nc)


def start_field(p: RunParams, start: str, nc: int, intact_from: int) -> StartField:
    """The field of ``start`` on ``nc`` columns whose crack-layer bonds are broken left
    of local column ``intact_from`` (the tip bond) and intact from it on."""
    check_start(start)
    if start == "homogeneous":
        raise ValueError("the homogeneous start needs no field")
    c, V = steady_speed(p) if start == "steady" else (0.0, 0.0)
    if math.isinf(c):
        raise ValueError("eps0 >= eps_c: no steady field (the whole crack layer breaks at once)")
    f = travelling_wave(c, p.n, p.crack_row, nc, intact_from)
    scale = p.eps0 * p.d
    tip = f[intact_from, p.crack_row + 1] - f[intact_from, p.crack_row]
    return StartField(f * scale, c, V, float(tip * scale / p.threshold))


@functools.lru_cache(maxsize=4)
def cached_start_field(p: RunParams, start: str, nc: int, intact_from: int) -> StartField:
    """``start_field``, kept for the runs of a Richardson pair (same lattice, same field)."""
    sf = start_field(p, start, nc, intact_from)
    sf.u.flags.writeable = False
    return sf


def in_equilibrium_below_threshold(sf: StartField | None, ws, wh, buf_u, threshold: float) -> bool:
    """True for a static start (c = 0) in which no intact bond reaches threshold: a fixed
    point of the dynamics, so nothing will ever break (the crack is arrested at once)."""
    if sf is None or sf.c != 0.0:
        return False
    stretch = np.diff(buf_u, axis=1) * ws[1:-1, :-1]
    shear = np.abs(np.diff(buf_u, axis=0)) * wh[2:-1]
    return bool(max(stretch.max(), shear.max(initial=0.0)) < threshold)


def travelling_wave(c: float, n: int, m: int, nc: int, intact_from: int) -> np.ndarray:
    """f (nc columns x n + 1 rows) for eps0 = d = 1: grips at 0 and n, crack layer
    (rows m, m + 1) broken left of ``intact_from``; c = 0 is the static equilibrium."""
    halves = [_Half(c, nc, m), _Half(c, nc, n - 1 - m)]  # rows 1..m; rows n-1..m+1
    intact = np.arange(intact_from, nc)
    force = np.zeros(nc)
    if intact.size:
        force[intact] = _bond_forces(halves, intact, float(n))
    f = np.empty((nc, n + 1))
    f[:, 0] = 0.0
    f[:, n] = n
    lo, hi = (h.field(force) for h in halves)
    f[:, 1:m + 1] = lo              # the crack bonds pull the lower half up
    f[:, m + 1:n] = n - hi[:, ::-1]  # and the upper half down
    return f


class _Half:
    """A half strip: its chain modes and, per mode, the factors of ``T - lam``."""

    def __init__(self, c: float, nc: int, rows: int):
        self.lam, self.phi = _chain_modes(rows)
        self.face = np.ascontiguousarray(self.phi[-1])
        self.factors = _factor_all(c, self.lam, nc)

    def face_response(self, force: np.ndarray) -> np.ndarray:
        """Displacement of the face row (sign: along the force) for bond forces ``force``."""
        out = np.empty(force.size)
        _face_sum(*self.factors, self.face, force, out)
        return out

    def field(self, force: np.ndarray) -> np.ndarray:
        """(columns x rows, numbered from the grip) displacement along the force."""
        out = np.empty((force.size, self.lam.size))
        _field(*self.factors, self.face, self.phi, force, out)
        return out


def _bond_forces(halves: list[_Half], intact: np.ndarray, grip: float) -> np.ndarray:
    """Forces of the intact crack-layer bonds: each stretches by the grips' opening
    less what the two faces give, F = grip - (G_lo + G_hi) F (GMRES, matrix-free)."""
    nc = halves[0].factors[0].shape[0]
    full = np.zeros(nc)

    def apply(F):
        full[intact] = F
        return F + sum(h.face_response(full)[intact] for h in halves)

    return _gmres(apply, np.full(intact.size, grip), GMRES_RTOL)


def _gmres(apply, b: np.ndarray, rtol: float, krylov: int = KRYLOV, restarts: int = 20):
    """x with |apply(x) - b| <= rtol |b|: restarted GMRES (Arnoldi with modified
    Gram-Schmidt, Givens rotations).  The start's system converges in about twenty
    products.  scipy's gmres does the same, but importing scipy.sparse.linalg cost a
    run's process a quarter of a second, and its small dense solves go through a
    threaded BLAS that stalls beside the kernels' threads on a loaded machine."""
    x = np.zeros_like(b)
    goal = rtol * math.sqrt(b @ b)
    for _ in range(restarts):
        r = b - apply(x)
        beta = math.sqrt(r @ r)
        if beta <= goal:
            return x
        V = np.empty((krylov + 1, b.size))
        H = np.zeros((krylov + 1, krylov))
        cs, sn, g = np.zeros(krylov), np.zeros(krylov), np.zeros(krylov + 1)
        V[0], g[0] = r / beta, beta
        for j in range(krylov):
            w = apply(V[j])
            for i in range(j + 1):
                H[i, j] = w @ V[i]
                w -= H[i, j] * V[i]
            h = math.sqrt(w @ w)
            for i in range(j):  # the earlier rotations, on the new column
                H[i, j], H[i + 1, j] = (cs[i] * H[i, j] + sn[i] * H[i + 1, j],
                                        cs[i] * H[i + 1, j] - sn[i] * H[i, j])
            rho = math.hypot(H[j, j], h)
            cs[j], sn[j] = H[j, j] / rho, h / rho
            H[j, j] = rho
            g[j + 1], g[j] = -sn[j] * g[j], cs[j] * g[j]
            if abs(g[j + 1]) <= goal or h == 0:
                break
            V[j + 1] = w / h
        y = np.zeros(j + 1)
        for i in range(j, -1, -1):  # back substitution
            y[i] = (g[i] - H[i, i + 1:j + 1] @ y[i + 1:]) / H[i, i]
        x = x + V[:j + 1].T @ y
    raise RuntimeError(f"the start's bond forces did not converge in {restarts} restarts")


def _chain_modes(rows: int) -> tuple[np.ndarray, np.ndarray]:
    """Eigenmodes of a half strip's vertical chain of ``rows`` beads, numbered from the
    grip (fixed, beyond the first) to the free face (the last): -H phi = lam phi with
    lam_k = 4 sin^2(theta_k/2), phi_k(j) ~ sin(theta_k j), theta_k = (2k - 1) pi/(2 rows + 1),
    orthonormal (rows x modes)."""
    theta = (2 * np.arange(1, rows + 1) - 1) * np.pi / (2 * rows + 1)
    phi = np.sin(np.outer(np.arange(1, rows + 1), theta))
    phi /= np.sqrt(np.sum(phi * phi, axis=0))
    return 4.0 * np.sin(theta / 2) ** 2, phi


@jit()
def _factor_all(c, lam, nc):
    """Thomas factors (lower multipliers, inverse pivots, upper) of T - lam_k for every mode:
    T the advection-diffusion operator along the strip, c (f[i+1] - f[i]) + f[i+1]
    + f[i-1] - 2 f[i], free at both ends.  Stored (columns x modes): the solves below
    run the modes side by side, which vectorises, where one mode's recurrence is a chain
    of dependent operations."""
    K = lam.size
    lo, di = np.zeros((nc, K)), np.empty((nc, K))
    up = np.full(nc, 1.0 + c)  # the same for every mode
    up[nc - 1] = 0.0
    for i in range(nc):
        for k in range(K):
            d = -(2.0 + c) - lam[k]
            if i == 0:
                d += 1.0
            if i == nc - 1:
                d += 1.0 + c
            di[i, k] = d
    for i in range(1, nc):
        for k in range(K):
            w = 1.0 / di[i - 1, k]
            lo[i, k] = w
            di[i, k] -= w * up[i - 1]
    return lo, 1.0 / di, up


@jit()
def _solve_all(lo, di, up, scale, force, x):
    """x[i, k] = ((T - lam_k)^-1 (scale_k force))[i] for every mode k."""
    nc, K = di.shape
    for k in range(K):
        x[0, k] = scale[k] * force[0]
    for i in range(1, nc):
        for k in range(K):
            x[i, k] = scale[k] * force[i] - lo[i, k] * x[i - 1, k]
    for k in range(K):
        x[nc - 1, k] *= di[nc - 1, k]
    for i in range(nc - 2, -1, -1):
        for k in range(K):
            x[i, k] = (x[i, k] - up[i] * x[i + 1, k]) * di[i, k]


@jit()
def _face_sum(lo, di, up, face, force, out):
    """out = -sum_k face_k^2 (T - lam_k)^-1 force."""
    nc, K = di.shape
    x = np.empty((nc, K))
    _solve_all(lo, di, up, face * face, force, x)
    for i in range(nc):
        s = 0.0
        for k in range(K):
            s += x[i, k]
        out[i] = -s


@jit()
def _field(lo, di, up, face, phi, force, out):
    """out[i, j] = -sum_k phi[j, k] face_k ((T - lam_k)^-1 force)[i]: the modes summed
    (a loop, not a matrix product: a threaded BLAS stalls beside the kernels' threads)."""
    nc, K = di.shape
    x = np.empty((nc, K))
    _solve_all(lo, di, up, face, force, x)
    for i in range(nc):
        for j in range(phi.shape[0]):
            s = 0.0
            for k in range(K):
                s += phi[j, k] * x[i, k]
            out[i, j] = -s
