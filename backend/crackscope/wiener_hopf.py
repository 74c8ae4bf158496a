"""The exact tip strain of a semi-infinite crack in an infinite strip (Wiener-Hopf).

The crack bond couples two uniform half strips, so the crack-line problem has
the kernel ``K = 1 + C_lo(lam) + C_hi(lam)`` (``C_N`` the compliance of a half
strip of N springs, see :func:`chain_compliance`) and the tip strain per unit
eps0 is (docs/steady.md)

* static (c = 0):  ``S0 = sqrt(n / GM)``, ``GM = exp(<log K(4 sin^2(theta/2))>_theta)``;
* steady at c = V eta/(k d):  ``S = sqrt(n) exp(I/pi)``,
  ``I = int_0^inf arg K(4 sin^2(t/2) + i c t) dt / t``.

``I`` is split into the first ``periods`` periods of the lattice (t < (2P+1) pi,
Gauss-Legendre on meshes graded towards t = 0 and each t = 2 pi m, where K
varies on the scales c, 1/n and sqrt(2 pi m c)) and the rest, where the slow
variable x = c t hardly changes within a period: there ``arg K`` is replaced by
its period average ``F(x)`` and ``int F(x) dx / x`` is done on fixed panels in
log x.  ``F`` depends on n alone, so its panels are cached per L/d: a point
costs the same few 1e4 kernel evaluations at any c and any L/d.  The error of
the period average falls as 1/P^2 (measured in docs/steady.md).

Closed forms as n -> inf (n = L/d; docs/steady.md): ``K -> coth(asinh(sin(theta/2)))``,
``GM -> 1 + sqrt(2)``, so ``k1 = GM -> 1 + sqrt 2`` and ``k2 = GM^(-1/2) -> (1 + sqrt 2)^(-1/2)``,
approached as ``exp(-pi/(4n))``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

K1_LIMIT = 1.0 + math.sqrt(2.0)          # lim k1 = lim GM as L/d -> inf
K2_LIMIT = K1_LIMIT ** -0.5              # lim k2
X_MAX = 1e6                              # beyond: F(x) = -2/x (error O(x^-3))


def chain_compliance(N, lam):
    """k * (face displacement / face force) of a half strip in one mode.

    A chain of N springs from a fixed grip to the face bead, each free bead
    tied to the ground with stiffness ``lam * k`` (``lam`` may be complex):
    ``1 / (2 sinh^2(q/2) + sinh(q) coth(N q))`` with ``4 sinh^2(q/2) = lam``.
    """
    lam = np.asarray(lam, dtype=complex)
    q = 2.0 * np.arcsinh(np.sqrt(lam) / 2.0)
    return 1.0 / (lam / 2.0 + np.sinh(q) / np.tanh(N * q))


def crack_halves(n: int) -> tuple[int, int]:
    """Springs below and above the crack layer: (m, n - m - 1)."""
    m = n // 2 - 1 if n % 2 == 0 else (n - 1) // 2
    return m, n - m - 1


def kernel(theta, x, n: int):
    """K at lam = 4 sin^2(theta/2) + i x (theta: the offset from the nearest 2 pi m)."""
    lo, hi = crack_halves(n)
    lam = 4.0 * np.sin(np.asarray(theta) / 2.0) ** 2 + 1j * np.asarray(x)
    return 1.0 + chain_compliance(lo, lam) + chain_compliance(hi, lam)


@dataclass(frozen=True)
class Quadrature:
    """The meshes of the exact solver; :meth:`refined` halves every step."""

    periods: int = 48            # periods integrated exactly (m = 1 .. periods)
    order: int = 8               # Gauss-Legendre points per panel
    first: float = 1e-2          # first graded panel / the kernel's smallest scale
    ratio: float = 1.4           # growth of successive graded panels
    x_panel: float = 0.5         # panel width in log x (period-averaged part)

    def refined(self) -> "Quadrature":
        return replace(self, periods=2 * self.periods, first=self.first / 4,
                       ratio=1.0 + (self.ratio - 1.0) / 2, x_panel=self.x_panel / 2)


DEFAULT = Quadrature()


@lru_cache(maxsize=64)
def _unit(order: int, panels: int):
    """Gauss nodes/weights on [0, 1]: ``panels`` equal panels of ``order`` points."""
    gx, gw = np.polynomial.legendre.leggauss(order)
    a = np.arange(panels)[:, None] / panels
    return (a + (gx + 1) / (2 * panels)).ravel(), np.tile(gw / (2 * panels), panels)


def _log_map(scale, q: Quadrature, top: float = math.pi):
    """Nodes on (0, top] resolving a feature of size ``scale`` (one row per scale).

    theta = d (e^(span u) - 1), d = first * scale: linear below d, then panels
    growing by ``ratio`` (geometric in theta) up to ``top``.
    """
    dmin = q.first * np.asarray(scale, dtype=float)[..., None]
    span = np.log1p(top / dmin)
    u, wu = _unit(q.order, max(1, math.ceil(float(np.max(span)) / math.log(q.ratio))))
    e = np.exp(span * u)
    return dmin * (e - 1.0), dmin * span * e * wu


def log_geometric_mean(n: int, q: Quadrature = DEFAULT) -> float:
    """<log K(4 sin^2(theta/2))> over theta in (0, pi): the static problem."""
    th, w = _log_map(1.0 / n, q)
    return float(np.sum(w * np.log(kernel(th, 0.0, n).real)) / math.pi)


def static_tip_strain(n: int, q: Quadrature = DEFAULT) -> float:
    """Exact sigma_M/sigma0 of a semi-infinite static crack, strip of n rows."""
    return math.sqrt(n / math.exp(log_geometric_mean(n, q)))


def _period_average(x: np.ndarray, n: int, q: Quadrature) -> np.ndarray:
    """F(x) = (1/pi) int_0^pi arg K(4 sin^2(theta/2) + i x) dtheta, for each x."""
    th, w = _log_map(np.minimum(np.sqrt(x), 1.0 / n), q)
    return np.sum(w * np.angle(kernel(th, x[:, None], n)), axis=1) / math.pi


class _Averaged:
    """int_{xa}^inf F(x) dx/x for one L/d: Gauss panels in log x, F cached per panel."""

    def __init__(self, n: int, q: Quadrature):
        self.n, self.q = n, q
        self.gx, self.gw = np.polynomial.legendre.leggauss(q.order)
        self.panels: dict[int, float] = {}

    def _panel(self, a: float, b: float) -> float:
        y = (a + b) / 2 + (b - a) / 2 * self.gx
        return float(np.sum((b - a) / 2 * self.gw * _period_average(np.exp(y), self.n, self.q)))

    def __call__(self, xa: float) -> float:
        h = self.q.x_panel
        ya, ytop = math.log(xa), math.log(X_MAX)
        if ya >= ytop:
            return -2.0 / xa
        k0 = math.floor(ya / h) + 1
        total = self._panel(ya, min(k0 * h, ytop))
        for k in range(k0, math.ceil(ytop / h)):
            if k not in self.panels:
                self.panels[k] = self._panel(k * h, min((k + 1) * h, ytop))
            total += self.panels[k]
        return total - 2.0 / X_MAX


@lru_cache(maxsize=16)
def _averaged(n: int, q: Quadrature) -> _Averaged:
    return _Averaged(n, q)


def exact_part(c: float, n: int, q: Quadrature, periods: int) -> float:
    """int_0^{(2P+1) pi} arg K / t dt: the first ``periods`` periods, exactly."""
    scale0 = min(c, 1.0 / n, 1.0 / (c * n * n), 1.0)
    t, w = _log_map(scale0, q)
    total = float(np.sum(w * np.angle(kernel(t, c * t, n)) / t))
    if periods == 0:
        return total
    m = np.arange(1, periods + 1, dtype=float)
    tc = 2.0 * math.pi * m[:, None]
    d, wd = _log_map(np.minimum(np.sqrt(c * tc[:, 0]), 1.0 / n), q)
    for sgn in (1.0, -1.0):
        t = tc + sgn * d
        total += float(np.sum(wd * np.angle(kernel(d, c * t, n)) / t))
    return total


def average_correction(c: float, xa: float, n: int, q: Quadrature) -> float:
    """The leading error of the period average beyond x = xa, subtracted.

    Per period m, exact minus averaged is (c^3/2) int (theta^2 - pi^2/3) B_xx dtheta,
    B(theta, x) = arg K / x (the odd orders vanish: K is even in theta); summed
    over m > P (cells of 2 pi c in x) it is -(c^2/4pi) int (theta^2 - pi^2/3) B_x(theta, xa).
    """
    th, w = _log_map(np.array([min(math.sqrt(xa), 1.0 / n)]), q)
    h = 1e-3 * xa
    B = [np.angle(kernel(th, x, n)) / x for x in (xa - h, xa + h)]
    Bx = (B[1] - B[0]) / (2 * h)
    return float(-(c * c / (4 * math.pi)) * 2 * np.sum(w * (th * th - math.pi**2 / 3) * Bx))


def steady_tip_strain(c: float, n: int, q: Quadrature = DEFAULT) -> float:
    """Exact S(c) for a steady crack at c = V eta/(k d) in an infinite strip of n rows."""
    if c <= 0:
        return static_tip_strain(n, q)
    if math.isinf(c):
        return 1.0
    periods = min(q.periods, max(4, math.ceil(40.0 / (2 * math.pi * c))))
    xa = c * (2 * periods + 1) * math.pi
    total = exact_part(c, n, q, periods) + _averaged(n, q)(xa) + average_correction(c, xa, n, q)
    return math.sqrt(n) * math.exp(total / math.pi)


def _mesh_nodes(scale: float, q: Quadrature) -> int:
    return q.order * max(1, math.ceil(math.log1p(math.pi / (q.first * scale)) / math.log(q.ratio)))


def _exact_scales(c: float, n: int, q: Quadrature) -> list[float]:
    return [min(c, 1.0 / n, 1.0 / (c * n * n), 1.0), min(math.sqrt(2 * math.pi * c), 1.0 / n)]


def kernel_evaluations(c: float, n: int, q: Quadrature = DEFAULT) -> int:
    """Kernel evaluations of one steady point once the averaged panels of its L/d are cached."""
    first, periods = _exact_scales(c, n, q)
    return _mesh_nodes(first, q) + (2 * q.periods + 2) * _mesh_nodes(periods, q)


def panel_evaluations(c: float, n: int, q: Quadrature = DEFAULT) -> int:
    """Kernel evaluations to fill the averaged panels of one L/d from c upwards."""
    xa = c * (2 * q.periods + 1) * math.pi
    panels = max(1, math.ceil((math.log(X_MAX) - math.log(xa)) / q.x_panel))
    return panels * q.order * _mesh_nodes(min(math.sqrt(xa), 1.0 / n), q)


def largest_array(c: float, n: int, q: Quadrature = DEFAULT) -> int:
    """Elements of the largest complex array a point allocates (the period meshes)."""
    return max(q.periods * _mesh_nodes(_exact_scales(c, n, q)[1], q),
               q.order * _mesh_nodes(min(math.sqrt(c), 1.0 / n), q))
