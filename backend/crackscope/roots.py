"""Brent's bracketed root of a scalar function (Brent 1973, ``zeroin``).

The steady speed of every V point with the steady start is such a root; scipy's
``brentq`` is the same method, but importing ``scipy.optimize`` cost a run's process
half a second.
"""

from __future__ import annotations

import math
from typing import Callable

MAX_ITERATIONS = 200


def bracketed_root(f: Callable[[float], float], a: float, b: float, *, rtol: float = 1e-12,
                   xtol: float = 1e-12) -> float:
    """x in [a, b] with f(x) = 0 to within xtol + rtol |x|; f(a) and f(b) of opposite sign."""
    fa, fb = f(a), f(b)
    if fa == 0:
        return a
    if fb == 0:
        return b
    if (fa > 0) == (fb > 0):
        raise ValueError(f"f(a) = {fa:g} and f(b) = {fb:g} do not bracket a root")
    c, fc = a, fa
    d = e = b - a
    for _ in range(MAX_ITERATIONS):
        if (fb > 0) == (fc > 0):        # keep the root between b and c
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):            # b is the best guess so far
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol = 2.0 * 2.2e-16 * abs(b) + 0.5 * (xtol + rtol * abs(b))
        m = 0.5 * (c - b)
        if abs(m) <= tol or fb == 0:
            return b
        if abs(e) >= tol and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:                   # secant
                p, q = 2.0 * m * s, 1.0 - s
            else:                        # inverse quadratic interpolation
                q, r = fa / fc, fb / fc
                p = s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0:
                q = -q
            p = abs(p)
            if 2.0 * p < min(3.0 * m * q - abs(tol * q), abs(e * q)):
                e, d = d, p / q
            else:                        # the interpolation would not shrink the bracket
                d = e = m
        else:
            d = e = m
        a, fa = b, fb
        b += d if abs(d) > tol else math.copysign(tol, m)
        fb = f(b)
    raise RuntimeError(f"no root within {MAX_ITERATIONS} iterations")
