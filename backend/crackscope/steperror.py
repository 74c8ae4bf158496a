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

from .kernels import EV_COL, EV_KIND, EV_ROW, LIGAMENT_MAX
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
#: A tip idle this many of its expected intervals (d over the prior speed), after
#: bonds broke off its line or ahead of it, has been left behind: the lattice shattered.
STALL_TIP_INTERVALS = 50.0
#: ... but never sooner than this many bead relaxation times eta/k.
STALL_BEAD_TIMES = 20.0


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
    stretch bonds of other rows) and where, and the furthest break of any kind."""

    def __init__(self, p: RunParams):
        self.row = p.crack_row
        self.d = p.d
        self.L = p.L
        self.limit = max(16, int(SHATTER_COLUMNS * p.n))
        self.forget()

    def forget(self) -> None:
        self.count = 0
        self.front = -math.inf    # the furthest column with a broken bond
        self._cols = [math.inf, -math.inf]
        self._rows = [math.inf, -math.inf]

    def forget_behind(self, x_tip: float) -> None:
        """Forget what broke once the tip has run on an ``L`` past all of it: the crack
        went through that damage (a live run is endless; its eps0 may change)."""
        if (self.front + 1) * self.d <= x_tip and (
                self.count == 0 or (self._cols[1] + 1) * self.d + self.L < x_tip):
            self.forget()

    def add(self, new: np.ndarray) -> None:
        """Count the off-line breaks among new break events."""
        if len(new):
            self.front = max(self.front, float(new[:, EV_COL].max()))
        off = new[(new[:, EV_KIND] != 0) | (new[:, EV_ROW] != self.row)]
        if len(off):
            self.count += len(off)
            self._cols = [min(self._cols[0], off[:, EV_COL].min()),
                          max(self._cols[1], off[:, EV_COL].max())]
            self._rows = [min(self._rows[0], off[:, EV_ROW].min()),
                          max(self._rows[1], off[:, EV_ROW].max())]

    def left_the_line(self, x_tip: float) -> bool:
        """Bonds broke off the crack line, or on it further ahead of the tip than
        the tip can jump (``kernels.LIGAMENT_MAX``)."""
        return self.count > 0 or (self.front + 1) * self.d > x_tip + LIGAMENT_MAX * self.d

    def verdict(self, x_tip: float, idle: float, stall_after: float,
                arrest_after: float) -> str | None:
        """"shattered", "arrested" or None (still running), for a tip at ``x_tip``
        that has not moved for ``idle`` time units."""
        left = self.left_the_line(x_tip)
        if self.count >= self.limit or left and idle >= min(stall_after, arrest_after):
            return "shattered"
        return "arrested" if idle >= arrest_after else None

    def idle_allowed(self, x_tip: float, stall_after: float, arrest_after: float) -> float:
        """How long the tip may stay put before ``verdict`` stops the run (a live chunk
        ends there, so the stop comes at the first step the rule holds)."""
        return min(stall_after, arrest_after) if self.left_the_line(x_tip) else arrest_after

    def describe(self, x_tip: float) -> str:
        parts = []
        if self.count:
            parts.append(f"{self.count} bonds broke off the crack line, at x = "
                         f"{self._cols[0] * self.d:g} to {self._cols[1] * self.d:g}, rows "
                         f"{self._rows[0]:g} to {self._rows[1]:g}")
        front = (self.front + 1) * self.d  # the far side of the furthest broken bond
        if front > x_tip + self.d:
            parts.append(f"breaks reached x = {front:g}, {front - x_tip:g} ahead of the tip")
        return ", ".join(parts + [f"with the tip at x = {x_tip:g}"])


def stall_time(p: RunParams, prior_V: float) -> float:
    """How long a tip may stay put, once the lattice broke off its line or ahead of
    it, before the run is reported as shattered (see ``STALL_TIP_INTERVALS``)."""
    return max(STALL_TIP_INTERVALS * p.d / prior_V, STALL_BEAD_TIMES * p.eta / p.k)
