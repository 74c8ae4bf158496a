"""Steady cracks as travelling waves, solved directly (no time stepping).

A steady crack moving at V to +i is ``u_ij(t) = f_j(s)``, ``s = i - V t / d``
(s in lattice spacings; the material flows to -s, so s > 0 is *ahead*).
From ``eta du/dt = k sum(u_nb - u)`` with ``du/dt = -(V/d) f_j'(s)``:

    c f_j'(s) + [f_j(s+1) + f_j(s-1) - 2 f_j(s)]
              + sum_vertical w (f_{j+-1}(s) - f_j(s)) = 0,     c = V eta / (k d),

the crack-layer bond (rows m, m+1) intact (w = 1) for s >= 0 and broken for
s < 0; grips f_0 = 0, f_n = n (eps0 = 1, d = 1); homogeneous far ahead and
relaxed far behind.  The crack-layer bond at column i reaches threshold when
the tip passes it (s = 0), so with S(V) = f_{m+1}(0) - f_m(0) (the tip strain
per unit eps0) the steady state needs eps0 * S = eps_c:

    eps0/eps_c = 1/S(V),   G/G0 = 1/S(V)^2.

Two independent solvers of the same equation (see docs/steady.md):

* ``grid``: s on a sub-lattice grid h = 1/M, first-order upwind advection,
  truncated ``behind``/``ahead`` lattice spacings, one sparse direct solve per
  M, Richardson extrapolation over M, 2M, 4M.  Gives the whole field, so it
  checks admissibility (no other bond reaches threshold).
* ``wh``: the exact continuous-s solution by Wiener-Hopf factorisation,
  ``S = sqrt(n) exp((1/pi) int_0^inf arg K(t) dt / t)``, K the crack-line
  kernel; a 1-D quadrature, affordable at any L/d.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy import optimize

from . import jsonsafe
from .params import RunParams
from .static import chain_compliance, crack_halves, semi_infinite_tip_strain

#: The grid solver is used up to this many unknowns at the finest M.
GRID_MAX_UNKNOWNS = 200_000
#: Default truncation, in units of L: measured in docs/steady.md.
BEHIND_L = 2.0
AHEAD_L = 2.0


# -- geometry ------------------------------------------------------------------
@dataclass(frozen=True)
class Geometry:
    """What the steady problem depends on: n = L/d, and the units of V."""

    n: int
    d: float = 1.0
    k_over_eta: float = 1.0      # k/eta; V0 = d/tau = k/eta (PHYSICS.md)

    @classmethod
    def of(cls, p) -> "Geometry":
        if isinstance(p, Geometry):
            return p
        if isinstance(p, RunParams):
            return cls(p.n, p.d, p.k / p.eta)
        if isinstance(p, (int, np.integer)):
            if p < 4:
                raise ValueError(f"L/d must be at least 4, got {p}")
            return cls(int(p))
        raise TypeError(f"expected RunParams, Geometry or L/d, got {type(p).__name__}")

    def c(self, V: float) -> float:
        """Dimensionless speed V eta / (k d)."""
        return V / (self.d * self.k_over_eta)

    def V(self, c: float) -> float:
        return c * self.d * self.k_over_eta

    def V0(self) -> float:
        return self.k_over_eta


# -- exact solver (Wiener-Hopf) --------------------------------------------------
_GLX, _GLW = np.polynomial.legendre.leggauss(8)


def _graded(a: float, b: float, first: float, ratio: float) -> np.ndarray:
    edges = [a]
    w = first
    while edges[-1] + w < b:
        edges.append(edges[-1] + w)
        w *= ratio
    edges.append(b)
    return np.array(edges)


def _gauss(edges: np.ndarray):
    a, b = edges[:-1, None], edges[1:, None]
    return ((a + b) / 2 + (b - a) / 2 * _GLX).ravel(), ((b - a) / 2 * _GLW).ravel()


def _arg_kernel(t, c: float, lo: int, hi: int):
    """arg K(t): K = 1 + C_lo + C_hi with lambda = 2 - 2 cos t + i c t."""
    lam = 2.0 - 2.0 * np.cos(t) + 1j * c * t
    return np.angle(1.0 + chain_compliance(lo, lam) + chain_compliance(hi, lam))


def _tail(X0: float) -> float:
    """int_{X0}^inf dx/x <arg K_inf(2 - 2cos(theta) + i x)>_theta (c t = x, t >> 1)."""
    th = np.linspace(0.0, 2 * np.pi, 64, endpoint=False)
    y, wy = _gauss(_graded(math.log(X0), math.log(X0) + 40.0, 0.05, 1.3))
    lam = 2 - 2 * np.cos(th)[None, :] + 1j * np.exp(y)[:, None]
    g = np.angle(1.0 + 2.0 * chain_compliance(10**6, lam)).mean(axis=1)
    return float(np.sum(wy * g))


def tip_strain_wh(c: float, n: int, X0: float = 40.0) -> float:
    """Exact S(c) for a semi-infinite steady crack in an infinite strip of n rows.

    ``S = sqrt(n) exp(I / pi)``, ``I = int_0^inf arg K(t) / t dt``.  The range
    t < X0/c is integrated by Gauss-Legendre on meshes graded towards t = 0
    and each t = 2 pi m (where K varies on the scales c, 1/n and sqrt(2 pi m c));
    beyond, t >> 1/c, the kernel is averaged over its 2 pi period (the
    slow variable c t is frozen within a period; error far below 1e-9).
    Cost grows as 1/c: about 3 s at c = 1e-3.
    """
    if c <= 0:
        return semi_infinite_tip_strain(n)
    if math.isinf(c):
        return 1.0
    lo, hi = crack_halves(n)
    x, w = _gauss(_graded(0.0, math.pi, 1e-3 * min(c, 1.0 / n), 1.6))
    total = float(np.sum(w * _arg_kernel(x, c, lo, hi) / x))
    periods = max(4, int(math.ceil(X0 / (2 * math.pi * c))))
    u, wu = _gauss(_graded(0.0, 1.0, 1e-3, 1.4))
    for m0 in range(1, periods + 1, 2000):
        ms = np.arange(m0, min(periods, m0 + 1999) + 1)
        dmin = 1e-2 * np.minimum(np.sqrt(2 * np.pi * c * ms), 1.0 / n)[:, None]
        span = np.log1p(np.pi / dmin)
        delta = dmin * np.expm1(span * u[None, :])
        jac = dmin * span * np.exp(span * u[None, :]) * wu[None, :]
        tc = 2 * np.pi * ms[:, None]
        for sgn in (1.0, -1.0):
            t = tc + sgn * delta
            total += float(np.sum(jac * _arg_kernel(t, c, lo, hi) / t))
    total += _tail(c * (2 * periods + 1) * math.pi)
    return math.sqrt(n) * math.exp(total / math.pi)


# -- grid solver -------------------------------------------------------------------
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


# -- the public API -------------------------------------------------------------------
@dataclass
class SteadyResult:
    V: float
    V_over_V0: float
    c: float                      # V eta / (k d)
    L_over_d: int
    S: float                      # tip strain / eps0
    G_over_G0: float
    eps0_over_epsc: float
    admissible: bool | None       # None: not checked (wh method)
    method: str
    S_wh: float | None = None
    S_by_M: list = field(default_factory=list)
    M: list = field(default_factory=list)
    observed_order: float = math.nan
    crack_ahead_ratio: float = math.nan
    stretch_ratio: float = math.nan
    shear_ratio: float = math.nan
    behind: float = math.nan
    ahead: float = math.nan
    wall_s: float = 0.0
    message: str = ""

    def to_dict(self) -> dict:
        return jsonsafe.encode(asdict(self))


def _grid_unknowns(n: int, M: int, behind: float, ahead: float) -> int:
    rows = (n - 1) // 2 if n % 2 else n - 1
    return rows * (int(round((behind + ahead) * M)) + 1)


def steady_point(p_or_geometry, V: float, M: int = 4, levels: int = 3, *,
                 method: str = "auto", behind: float | None = None,
                 ahead: float | None = None, check_wh: bool = True) -> SteadyResult:
    """The steady crack at speed V: G/G0 and eps0/eps_c that drive it.

    ``p_or_geometry``: a RunParams (E, eta, d, L are used; V in its units) or
    an int L/d (V then in units of d k/eta).  ``method``: "grid" (sub-lattice
    sparse solves at M, 2M, .. 2^(levels-1) M and Richardson), "wh" (exact
    quadrature), "auto" (grid where it fits GRID_MAX_UNKNOWNS, else wh).
    ``behind``/``ahead``: truncation in lattice spacings (default 2 L each).
    """
    t0 = time.perf_counter()
    g = Geometry.of(p_or_geometry)
    if not (V > 0):
        raise ValueError(f"V must be positive, got {V}")
    c = g.c(V)
    n = g.n
    behind = BEHIND_L * n if behind is None else behind
    ahead = AHEAD_L * n if ahead is None else ahead
    Ms = [M * 2**i for i in range(levels)]
    if method == "auto":
        method = "grid" if _grid_unknowns(n, Ms[-1], behind, ahead) <= GRID_MAX_UNKNOWNS else "wh"
    if method not in ("grid", "wh"):
        raise ValueError(f"method must be grid, wh or auto, got {method!r}")
    res = dict(V=V, V_over_V0=V / g.V0(), c=c, L_over_d=n, method=method,
               behind=behind, ahead=ahead)
    if math.isinf(c):
        return SteadyResult(**res, S=1.0, G_over_G0=1.0, eps0_over_epsc=1.0,
                            admissible=True, S_wh=1.0, wall_s=time.perf_counter() - t0,
                            message="V = inf: the limit eps0 -> eps_c")
    S_wh = tip_strain_wh(c, n) if (check_wh or method == "wh") else None
    if method == "wh":
        S = S_wh
        res.update(admissible=None, message="admissibility not checked by the wh method")
    else:
        sols = [solve_grid(c, n, Mi, behind, ahead) for Mi in Ms]
        S, order = richardson([s.S for s in sols])
        fine = sols[-1]
        tol = 1e-9
        adm = (fine.crack_ahead_ratio <= 1 + tol and fine.stretch_ratio < 1
               and fine.shear_ratio < 1)
        res.update(admissible=bool(adm), S_by_M=[s.S for s in sols], M=Ms,
                   observed_order=order, crack_ahead_ratio=fine.crack_ahead_ratio,
                   stretch_ratio=fine.stretch_ratio, shear_ratio=fine.shear_ratio)
        if not adm:
            res["message"] = "inadmissible: another bond reaches threshold first"
    return SteadyResult(**res, S=S, G_over_G0=S**-2, eps0_over_epsc=1.0 / S, S_wh=S_wh,
                        wall_s=time.perf_counter() - t0)


def limits(p_or_geometry) -> dict:
    """The V -> 0 and V -> inf limits of G/G0 (exact, semi-infinite crack)."""
    g = Geometry.of(p_or_geometry)
    S0 = semi_infinite_tip_strain(g.n)
    return {"V_to_0": {"S": S0, "G_over_G0": S0**-2},
            "V_to_inf": {"S": 1.0, "G_over_G0": 1.0}}


def steady_for_G(p, G_over_G0: float, *, method: str = "wh", M: int = 4,
                 rtol: float = 1e-10) -> SteadyResult:
    """The steady speed at G/G0: the root of G/G0(V) = target (increasing in V).

    Below the V -> 0 limit no steady crack exists (V = 0, arrested); at and
    above 1 the speed is infinite.  The root is found with the exact (wh)
    solver; ``method="grid"`` then re-solves at that V on the grid (admissibility).
    """
    t0 = time.perf_counter()
    g = Geometry.of(p)
    if not (G_over_G0 > 0):
        raise ValueError(f"G/G0 must be positive, got {G_over_G0}")
    if G_over_G0 >= 1.0:
        return steady_point(g, math.inf)
    lower = semi_infinite_tip_strain(g.n) ** -2
    if G_over_G0 <= lower:
        return SteadyResult(V=0.0, V_over_V0=0.0, c=0.0, L_over_d=g.n,
                            S=G_over_G0**-0.5, G_over_G0=G_over_G0,
                            eps0_over_epsc=G_over_G0**0.5, admissible=None, method="wh",
                            wall_s=time.perf_counter() - t0,
                            message=f"below the static threshold G/G0 = {lower:.6g}: no propagation")
    target = math.log(G_over_G0)
    fun = lambda lc: -2.0 * math.log(tip_strain_wh(math.exp(lc), g.n)) - target  # noqa: E731
    lo, hi = math.log(1e-2), math.log(1e2)
    while fun(lo) > 0 and lo > math.log(1e-6):
        lo -= math.log(10)
    while fun(hi) < 0:
        hi += math.log(10)
    lc = optimize.brentq(fun, lo, hi, rtol=rtol, xtol=1e-12)
    r = steady_point(g, g.V(math.exp(lc)), M=M, method=method)
    r.wall_s = time.perf_counter() - t0
    return r


def steady_curve(p, *, V: list[float] | None = None, G_over_G0: list[float] | None = None,
                 method: str = "wh", M: int = 4) -> list[SteadyResult]:
    """The V-G curve at the speeds V, or at the G/G0 values given."""
    if (V is None) == (G_over_G0 is None):
        raise ValueError("give exactly one of V and G_over_G0")
    if V is not None:
        return [steady_point(p, v, M=M, method=method) for v in V]
    return [steady_for_G(p, x, method=method, M=M) for x in G_over_G0]
