"""The exponent nu of V ~ G^nu in the scaling regime, and how nu - 1 falls with d/L.

Two definitions of the regime (docs/steady.md).  Sliding: 3 G_lb < G/G0 < 0.5,
G_lb the exact V -> 0 limit (it moves down with d/L); fixed: 0.02 < G/G0 < 0.2
(FIXED_WINDOW).  Seven G/G0 log-spaced across either; nu = least-squares slope
of log V against log G through the central three (the paper's rule) and through
all seven.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize

from .steady import steady_for_G
from .wiener_hopf import static_tip_strain


def regime(n: int, points: int = 7, lo_factor: float = 3.0, hi: float = 0.5) -> np.ndarray:
    return np.geomspace(lo_factor * static_tip_strain(n) ** -2, hi, points)


def exponent(n: int, points: int = 7, lo_factor: float = 3.0, hi: float = 0.5) -> dict:
    """nu at L/d = n by both rules, from the exact steady solver (V in units d k/eta)."""
    g_lb = static_tip_strain(n) ** -2
    G = regime(n, points, lo_factor, hi)
    c = np.array([steady_for_G(n, float(x)).c for x in G])
    mid = slice(points // 2 - 1, points // 2 + 2)
    nu3 = float(np.polyfit(np.log(G[mid]), np.log(c[mid]), 1)[0])
    nu_all = float(np.polyfit(np.log(G), np.log(c), 1)[0])
    return {"L_over_d": n, "G_lb": g_lb, "k1": g_lb * n, "G_over_G0": G.tolist(),
            "V_over_V0": c.tolist(), "nu": nu3, "nu_all": nu_all,
            "central": [points // 2 - 1, points // 2 + 1]}


def _rms(r) -> float:
    return float(np.sqrt(np.mean(np.square(r))))


def fit_nu_minus_1(n, nu) -> dict:
    """Fits of nu - 1 against d/L = 1/n, each with its rms residual in nu.

    ``power``: A (d/L)^a; ``log``: B / (ln(L/d) - C); ``offset``: nu_inf + A (d/L)^a
    (is the limit 1?); ``local``: the power between neighbours (a pure power law
    keeps it constant).
    """
    n = np.asarray(n, float)
    y = np.asarray(nu, float) - 1.0
    x = np.log(n)
    a, b = np.polyfit(-x, np.log(y), 1)
    power = {"A": float(math.exp(b)), "a": float(a),
             "rms": _rms(math.exp(b) * n ** -a - y)}
    (B, C), _ = optimize.curve_fit(lambda x, B, C: B / (x - C), x, y, p0=(1.0, 0.0))
    log = {"B": float(B), "C": float(C), "rms": _rms(B / (x - C) - y)}
    try:
        (ni, A3, a3), _ = optimize.curve_fit(lambda x, ni, A, a: ni - 1 + A * np.exp(-a * x),
                                             x, y, p0=(1.0, power["A"], power["a"]), maxfev=20000)
        offset = {"nu_inf": float(ni), "A": float(A3), "a": float(a3),
                  "rms": _rms(ni - 1 + A3 * np.exp(-a3 * x) - y)}
    except RuntimeError:
        offset = None
    local = [{"from": int(n0), "to": int(n1), "a": float(-math.log(y1 / y0) / math.log(n1 / n0))}
             for n0, n1, y0, y1 in zip(n, n[1:], y, y[1:])]
    return {"power": power, "log": log, "offset": offset, "local": local}


#: The wide strip's V -> 0 law G/G0 = A0 c - B c^(3/2) (c = V eta/(k d); docs/steady.md):
#: A0 = (1 + sqrt 2)/2 (derived: docs/steady.md) and B fitted at L/d = 1e12 (reproduce
#: task slope_at_0).
WIDE_STRIP_A0 = (1.0 + math.sqrt(2.0)) / 2
WIDE_STRIP_B = 0.99455


def wide_strip_c(G: float) -> float:
    """c = V eta/(k d) of the two-term wide-strip law at G/G0 = G (up to its maximum,
    G/G0 = 0.2635 at c = 0.655; None above it: the law holds only for small c)."""
    law = lambda c: WIDE_STRIP_A0 * c - WIDE_STRIP_B * c**1.5 - G  # noqa: E731
    top = (2 * WIDE_STRIP_A0 / (3 * WIDE_STRIP_B)) ** 2
    if law(top) < 0:
        return None
    return optimize.brentq(law, 1e-300, top, xtol=1e-300, rtol=1e-14)


def slopes(G, c) -> tuple[float, float]:
    """(nu through the central three, nu through all) of log c against log G."""
    G, c = np.log(np.asarray(G, float)), np.log(np.asarray(c, float))
    k = len(G) // 2
    return (float(np.polyfit(G[k - 1:k + 2], c[k - 1:k + 2], 1)[0]),
            float(np.polyfit(G, c, 1)[0]))


def wide_strip_nu(n: int, points: int = 7) -> float:
    """nu by the paper's rule if the curve were the two-term wide-strip law (no lower bound)."""
    G = regime(n, points)[points // 2 - 1:points // 2 + 2]
    return slopes(G, [wide_strip_c(float(g)) for g in G])[0]


#: The fixed definition of the scaling regime (G/G0): it does not move with d/L.
FIXED_WINDOW = (0.02, 0.2)


def fixed_G(points: int = 7) -> list[float]:
    return [float(f"{g:.12g}") for g in np.geomspace(*FIXED_WINDOW, points)]


def fixed_exponent(n: int, c) -> dict:
    """nu on the fixed window at L/d = n from the exact c at ``fixed_G()``: central
    three, all seven and the end points; None where the window reaches the lower bound."""
    G = fixed_G(len(c))
    if G[0] <= static_tip_strain(n) ** -2:
        return {"L_over_d": n, "nu": None, "nu_all": None, "nu_ends": None}
    nu3, nu_all = slopes(G, c)
    ends = math.log(c[-1] / c[0]) / math.log(G[-1] / G[0])
    return {"L_over_d": n, "nu": nu3, "nu_all": nu_all, "nu_ends": ends}


def wide_strip_fixed_nu(points: int = 7) -> dict:
    """The two-term law's nu on the fixed window (what the fixed window tends to)."""
    G = fixed_G(points)
    c = [wide_strip_c(g) for g in G]
    nu3, nu_all = slopes(G, c)
    return {"nu": nu3, "nu_all": nu_all,
            "nu_ends": math.log(c[-1] / c[0]) / math.log(G[-1] / G[0])}
