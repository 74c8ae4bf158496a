"""What the time step does to V: the error bound of one run, the Richardson
pair and its asymptotic check, and the breaks off the crack line.

Forward Euler's error in V is first order in the tip advance per step
``s = V dt/d``: ``|dV/V| <= STEP_ERROR_PER_SITE * s`` from the slow end to
0.998 eps_c (docs/accuracy.md has the measurements).  A pair at dt and dt/r
cancels the first-order term; what is left is about twice the square of the
fine run's first-order error, which the pair itself measures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .kernels import EV_COL, EV_KIND, EV_ROW
from .params import RunParams

#: |dV/V| <= STEP_ERROR_PER_SITE * V dt/d for one run (measured: 0.25 at the slow
#: end, 0.3 at 0.99 eps_c, 0.41 at 0.998 eps_c).
STEP_ERROR_PER_SITE = 0.5
#: Above this tip advance per step the step sets V (at one site per step V = d/dt).
LIMITED_SITES_PER_STEP = 0.25
#: A pair is asymptotic when the fine run's first-order error it implies is at
#: most this (then the first-order term dominates and cancels).
ASYMPTOTIC_CORRECTION = 0.1
#: The residual of an asymptotic pair is at most RESIDUAL_FACTOR times the square
#: of the fine run's first-order error (measured: about 2).
RESIDUAL_FACTOR = 4.0
#: How many times an extrapolating preset halves its pair before it gives up.
MAX_REFINE = 2
#: Bonds broken off the crack line after which a run stops as "shattered", in
#: units of L/d (a column's worth of bonds, four times over).
SHATTER_COLUMNS = 4.0


def is_step_limited(sites_per_step: float, acc) -> bool:
    """The step may set V beyond the preset's stated bound."""
    return (sites_per_step > LIMITED_SITES_PER_STEP
            or STEP_ERROR_PER_SITE * sites_per_step > acc.V_bound)


def single_run_sites_per_step(acc) -> float | None:
    """The tip advance per step at which one run, without a Richardson pair (a
    live session), meets the preset's bound."""
    if acc.sites_per_step is None:
        return None
    return min(acc.sites_per_step, acc.V_bound / STEP_ERROR_PER_SITE)


def judge_single_run(r, acc, *, at_floor: bool = False) -> None:
    """Set the step's share of the error of one run (in place)."""
    if not (math.isfinite(r.V) and r.V > 0):
        r.sites_per_step = 0.0 if r.V == 0 else math.nan
        r.step_bound = 0.0 if r.V == 0 else math.nan
        return
    d = r.params["d"]
    r.sites_per_step = r.V * r.dt / d
    r.step_bound = STEP_ERROR_PER_SITE * r.sites_per_step
    r.step_limited = at_floor or is_step_limited(r.sites_per_step, acc)
    r.V_err = math.hypot(r.stat_err, r.step_bound * r.V)


@dataclass(frozen=True)
class Pair:
    V: float                 # the extrapolated speed
    ratio: float             # dt_coarse / dt_fine
    correction: float        # |V - V_fine| / V_fine: the fine run's first-order error
    bound: float             # relative residual of V
    asymptotic: bool
    stat_weight_fine: float
    stat_weight_coarse: float


def extrapolate_pair(coarse, fine) -> Pair:
    """V* = (r V_f - V_c)/(r - 1) and whether the pair may be trusted."""
    r = coarse.dt / fine.dt
    Vc, Vf = coarse.V, fine.V
    V = (r * Vf - Vc) / (r - 1.0)
    corr = abs(V - Vf) / Vf if Vf > 0 else math.inf
    asymptotic = (r > 1.0 + 1e-9 and Vc > 0 and Vf > 0 and corr <= ASYMPTOTIC_CORRECTION
                  and coarse.sites_per_step <= LIMITED_SITES_PER_STEP
                  and fine.sites_per_step <= LIMITED_SITES_PER_STEP)
    first_order = max(corr, 0.5 * STEP_ERROR_PER_SITE * fine.sites_per_step)
    return Pair(V, r, corr, RESIDUAL_FACTOR * first_order**2, asymptotic,
                r / (r - 1.0), 1.0 / (r - 1.0))


class OffLineBreaks:
    """Counts the bonds that broke off the crack line (shear bonds anywhere,
    stretch bonds of other rows) and where."""

    def __init__(self, p: RunParams):
        self.row = p.crack_row
        self.d = p.d
        self.limit = max(16, int(SHATTER_COLUMNS * p.n))
        self.count = 0
        self._cols = [math.inf, -math.inf]
        self._rows = [math.inf, -math.inf]

    def add(self, new: np.ndarray) -> None:
        """Count the off-line breaks among new break events."""
        off = new[(new[:, EV_KIND] != 0) | (new[:, EV_ROW] != self.row)]
        if len(off):
            self.count += len(off)
            self._cols = [min(self._cols[0], off[:, EV_COL].min()),
                          max(self._cols[1], off[:, EV_COL].max())]
            self._rows = [min(self._rows[0], off[:, EV_ROW].min()),
                          max(self._rows[1], off[:, EV_ROW].max())]

    def describe(self, x_tip: float) -> str:
        return (f"{self.count} bonds broke off the crack line, at x = "
                f"{self._cols[0] * self.d:g} to {self._cols[1] * self.d:g}, rows "
                f"{self._rows[0]:g} to {self._rows[1]:g}, with the tip at x = {x_tip:g}")
