"""Steady cracks as travelling waves, solved directly (no time stepping).

A steady crack moving at V to +i is ``u_ij(t) = f_j(s)``, ``s = i - V t / d``
(s in lattice spacings; the material flows to -s, so s > 0 is *ahead*).
From ``eta du/dt = k sum(u_nb - u)`` with ``du/dt = -(V/d) f_j'(s)``:

    c f_j'(s) + [f_j(s+1) + f_j(s-1) - 2 f_j(s)]
              + sum_vertical w (f_{j+-1}(s) - f_j(s)) = 0,     c = V eta / (k d),

the crack-layer bond (rows m, m+1) intact (w = 1) for s >= 0 and broken for
s < 0; grips f_0 = 0, f_n = n (eps0 = 1, d = 1); homogeneous far ahead and
relaxed far behind.  With S(V) = f_{m+1}(0) - f_m(0) (the tip strain per unit
eps0) the steady state needs eps0 * S = eps_c: ``eps0/eps_c = 1/S``, ``G/G0 = 1/S^2``.

Two independent solvers of the same equation (docs/steady.md): ``grid``
(steady_grid.py: sub-lattice sparse solves, Richardson, the whole field and its
admissibility) and ``wh`` (wiener_hopf.py: the exact Wiener-Hopf quadrature,
relative error of S below 1e-9 at any L/d and V).  Neither builds the lattice
of a RunParams: :func:`check_cost` bounds what each really needs.
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import asdict, dataclass, field

from . import jsonsafe
from .params import RunParams
from .roots import bracketed_root
from .steady_grid import grid_bytes, grid_unknowns, richardson, solve_grid
from .wiener_hopf import (DEFAULT, K1_LIMIT, K2_LIMIT, Quadrature, kernel_evaluations,
                          largest_array, panel_evaluations, static_tip_strain,
                          steady_tip_strain)

#: ``auto`` uses the grid solver up to this many unknowns at the finest M.
GRID_MAX_UNKNOWNS = 200_000
#: Default truncation, in units of L: measured in docs/steady.md.
BEHIND_L = AHEAD_L = 2.0
#: L/d the exact solver accepts (its meshes grow like log L/d; float64 resolves 1/n).
WH_MAX_N = 10**12


class SteadyInputError(ValueError):
    """A steady problem refused: names the field and the rule it breaks."""

    def __init__(self, field: str, rule: str):
        self.field, self.rule = field, rule
        super().__init__(f"{field}: {rule}")


#: Memory and kernel evaluations (about 1.4 us each) one steady point may cost unless
#: its caller gives other limits (the CLI: ``Settings.steady_max_*``).
STEADY_MAX_BYTES, STEADY_MAX_EVALUATIONS = 2 * 1024**3, 2e7


@dataclass(frozen=True)
class SteadyLimits:
    max_bytes: float = STEADY_MAX_BYTES
    max_evaluations: float = STEADY_MAX_EVALUATIONS


def tip_strain_wh(c: float, n: int, q: Quadrature = DEFAULT) -> float:
    """Exact S(c) (wiener_hopf.steady_tip_strain)."""
    return steady_tip_strain(c, n, q)


# -- geometry ------------------------------------------------------------------
@dataclass(frozen=True)
class Geometry:
    """What the steady problem depends on: n = L/d, and the units of V."""

    n: int
    d: float = 1.0
    k_over_eta: float = 1.0      # k/eta; V0 = d/tau = k/eta (docs/physics.md)

    @classmethod
    def of(cls, p) -> "Geometry":
        if isinstance(p, Geometry):
            return p
        if isinstance(p, RunParams):
            return cls(p.n, p.d, p.k / p.eta)
        if isinstance(p, numbers.Real) and not isinstance(p, bool):
            return cls.physical(E=1.0, eta=1.0, d=1.0, L=float(p))   # V in units of d k/eta
        raise TypeError(f"expected RunParams, Geometry or L/d, got {type(p).__name__}")

    @classmethod
    def physical(cls, *, E: float | None = None, eta: float | None = None,
                 d: float | None = None, L: float | None = None) -> "Geometry":
        """From the material and strip (RunParams' defaults for what is not given)."""
        f = RunParams.model_fields
        E, eta, d, L = (f[k].default if v is None else v
                        for k, v in (("E", E), ("eta", eta), ("d", d), ("L", L)))
        for name, v in (("E", E), ("eta", eta), ("d", d), ("L", L)):
            if not (math.isfinite(v) and v > 0):
                raise SteadyInputError(name, f"must be a positive number, got {v:g}")
        q = round(L / d)
        if abs(L / d - q) > 1e-9 * max(1.0, L / d):
            raise SteadyInputError("L/d", f"must be a whole number, got {L / d:g}")
        if q < 4:
            raise SteadyInputError("L/d", f"must be at least 4, got {q}")
        return cls(int(q), d, E * d / eta)

    def c(self, V: float) -> float:
        """Dimensionless speed V eta / (k d)."""
        return V / (self.d * self.k_over_eta)

    def V(self, c: float) -> float:
        return c * self.d * self.k_over_eta

    def V0(self) -> float:
        return self.k_over_eta


def check_cost(n: int, c: float, method: str, Ms=(), behind: float = 0.0,
               ahead: float = 0.0, q: Quadrature = DEFAULT,
               limits: SteadyLimits = SteadyLimits()) -> dict:
    """What a steady point needs; SteadyInputError where it exceeds the limits.

    ``wh``: kernel evaluations (time) and its largest array (memory), at any c
    (the panels of the period average counted as if not yet cached).  ``grid``:
    the memory of its LU factors at the finest M (:func:`steady_grid.grid_bytes`).
    """
    if method == "grid":
        need = grid_bytes(n, max(Ms), behind, ahead)
        if need > limits.max_bytes:
            raise SteadyInputError(
                "L/d", f"the grid method at L/d = {n}, M = {max(Ms)} needs about "
                f"{need / 2**30:.3g} GiB for its LU factors, above the limit of "
                f"{limits.max_bytes / 2**30:.3g} GiB (CRACKSCOPE_STEADY_MAX_BYTES); "
                "the exact method (wh) needs no grid")
        return {"method": "grid", "bytes": need, "unknowns": grid_unknowns(n, max(Ms), behind, ahead)}
    if n > WH_MAX_N:
        raise SteadyInputError("L/d", f"must be at most {WH_MAX_N:.0e} for the exact solver, got {n}")
    evals = kernel_evaluations(c, n, q) + (panel_evaluations(c, n, q) if c > 0 else 0)
    need = 16 * 8 * largest_array(c, n, q)            # complex, a few temporaries
    if evals > limits.max_evaluations:
        raise SteadyInputError(
            "V", f"the exact solver would need {evals:.3g} kernel evaluations at "
            f"V eta/(k d) = {c:.3g}, above the limit of {limits.max_evaluations:.3g} "
            "(CRACKSCOPE_STEADY_MAX_EVALUATIONS)")
    if need > limits.max_bytes:
        raise SteadyInputError("L/d", f"the exact solver would need {need / 2**30:.3g} GiB, "
                               f"above the limit of {limits.max_bytes / 2**30:.3g} GiB")
    return {"method": "wh", "kernel_evaluations": evals, "bytes": need}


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


def steady_point(p_or_geometry, V: float, M: int = 4, levels: int = 3, *,
                 method: str = "auto", behind: float | None = None,
                 ahead: float | None = None, check_wh: bool = True,
                 q: Quadrature = DEFAULT, limits: SteadyLimits = SteadyLimits()) -> SteadyResult:
    """The steady crack at speed V: G/G0 and eps0/eps_c that drive it.

    ``p_or_geometry``: a RunParams or Geometry (V in its units) or an L/d
    (V then in units of d k/eta).  ``method``: "grid" (sub-lattice sparse solves
    at M, 2M, .. 2^(levels-1) M and Richardson), "wh" (exact quadrature), "auto"
    (grid where it fits GRID_MAX_UNKNOWNS, else wh).  ``behind``/``ahead``:
    truncation in lattice spacings (default 2 L each).  Refused with
    SteadyInputError where the method would exceed its cost limits.
    """
    t0 = time.perf_counter()
    g = Geometry.of(p_or_geometry)
    if not (V > 0):
        raise SteadyInputError("V", f"must be positive, got {V}")
    if M < 1 or levels < 1:
        raise SteadyInputError("M", f"M and levels must be at least 1, got {M}, {levels}")
    c = g.c(V)
    n = g.n
    behind = BEHIND_L * n if behind is None else behind
    ahead = AHEAD_L * n if ahead is None else ahead
    Ms = [M * 2**i for i in range(levels)]
    if method == "auto":
        method = "grid" if grid_unknowns(n, Ms[-1], behind, ahead) <= GRID_MAX_UNKNOWNS else "wh"
    if method not in ("grid", "wh"):
        raise SteadyInputError("method", f"must be grid, wh or auto, got {method!r}")
    res = dict(V=V, V_over_V0=V / g.V0(), c=c, L_over_d=n, method=method,
               behind=behind, ahead=ahead)
    if math.isinf(c):
        return SteadyResult(**res, S=1.0, G_over_G0=1.0, eps0_over_epsc=1.0,
                            admissible=True, S_wh=1.0, wall_s=time.perf_counter() - t0,
                            message="V = inf: the limit eps0 -> eps_c")
    check_cost(n, c, method, Ms, behind, ahead, q, limits)
    S_wh = steady_tip_strain(c, n, q) if (check_wh or method == "wh") else None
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


def limits(p_or_geometry, q: Quadrature = DEFAULT) -> dict:
    """The bounds of the V-G curve at this L/d (exact, semi-infinite crack).

    V -> 0: G/G0 -> 1/S0^2 = k1 d/L, k1 = GM, the static k2 = S0 (d/L)^(1/2) = k1^(-1/2);
    V -> inf: G/G0 -> 1.  ``*_limit``: the closed forms as d/L -> 0, approached as
    k1 = (1 + sqrt 2) exp(-pi d/(4 L)) (docs/steady.md).
    """
    g = Geometry.of(p_or_geometry)
    n = g.n
    S0 = static_tip_strain(n, q)
    return {"L_over_d": n, "k1": n / S0**2, "k2": S0 / math.sqrt(n),
            "k1_limit": K1_LIMIT, "k2_limit": K2_LIMIT,
            "k1_asymptote": K1_LIMIT * math.exp(-math.pi / (4 * n)),
            "V_to_0": {"S": S0, "G_over_G0": S0**-2},
            "V_to_inf": {"S": 1.0, "G_over_G0": 1.0}}


def steady_for_G(p, G_over_G0: float, *, method: str = "wh", M: int = 4,
                 rtol: float = 1e-10, q: Quadrature = DEFAULT,
                 limits: SteadyLimits = SteadyLimits()) -> SteadyResult:
    """The steady speed at G/G0: the root of G/G0(V) = target (increasing in V).

    Below the V -> 0 limit no steady crack exists (V = 0, arrested); at and
    above 1 the speed is infinite.  The root is found with the exact (wh)
    solver; ``method="grid"`` then re-solves at that V on the grid (admissibility).
    """
    t0 = time.perf_counter()
    g = Geometry.of(p)
    if not (G_over_G0 > 0):
        raise SteadyInputError("G/G0", f"must be positive, got {G_over_G0}")
    if G_over_G0 >= 1.0:
        return steady_point(g, math.inf)
    lower = static_tip_strain(g.n, q) ** -2
    if G_over_G0 <= lower:
        return SteadyResult(V=0.0, V_over_V0=0.0, c=0.0, L_over_d=g.n,
                            S=G_over_G0**-0.5, G_over_G0=G_over_G0,
                            eps0_over_epsc=G_over_G0**0.5, admissible=None, method="wh",
                            wall_s=time.perf_counter() - t0,
                            message=f"below the static threshold G/G0 = {lower:.6g}: no propagation")
    target = math.log(G_over_G0)
    fun = lambda lc: -2.0 * math.log(steady_tip_strain(math.exp(lc), g.n, q)) - target  # noqa: E731
    guess = G_over_G0 / (K1_LIMIT / 2)            # the wide strip's linear law (docs/steady.md)
    lo, hi = math.log(guess / 4), math.log(guess * 4)
    while fun(lo) > 0:
        lo -= math.log(10)
        check_cost(g.n, math.exp(lo), "wh", q=q, limits=limits)
    while fun(hi) < 0:
        hi += math.log(10)
    lc = bracketed_root(fun, lo, hi, rtol=rtol, xtol=1e-12)
    r = steady_point(g, g.V(math.exp(lc)), M=M, method=method, q=q, limits=limits)
    r.wall_s = time.perf_counter() - t0
    return r


def steady_curve(p, *, V: list[float] | None = None, G_over_G0: list[float] | None = None,
                 method: str = "wh", M: int = 4,
                 limits: SteadyLimits = SteadyLimits()) -> list[SteadyResult]:
    """The V-G curve at the speeds V, or at the G/G0 values given."""
    if (V is None) == (G_over_G0 is None):
        raise ValueError("give exactly one of V and G_over_G0")
    if V is not None:
        return [steady_point(p, v, M=M, method=method, limits=limits) for v in V]
    return [steady_for_G(p, x, method=method, M=M, limits=limits) for x in G_over_G0]


def curve_G(n: int, points: int = 12) -> list[float]:
    """The CLI's curve: ``points`` G/G0 log-spaced from 1.02 x the lower bound to 0.95."""
    import numpy as np

    lower = static_tip_strain(n) ** -2
    return [float(x) for x in np.geomspace(lower * 1.02, 0.95, points)]


point, for_G, curve = steady_point, steady_for_G, steady_curve  # crackscope.steady.*
