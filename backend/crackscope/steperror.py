"""What the time step does to V: the error bound of one run, the Richardson
pair and its asymptotic check, and the breaks off the crack line.

Forward Euler's error in V is first order in the tip advance per step
``s = V dt/d``: ``|dV/V| <= step_error_per_site(p) * s``, which is
STEP_ERROR_PER_SITE except on the slow branch of a crack whose speed is very
sensitive to its load (near the lower bound of a thin strip; docs/accuracy.md
derives it and has the measurements).  A pair at dt and dt/r cancels the
first-order term; what is left is about twice the square of the fine run's
first-order error, which the pair itself measures.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np

from .kernels import EV_COL, EV_KIND, EV_ROW, LIGAMENT_MAX
from .params import RunParams

#: |dV/V| <= STEP_ERROR_PER_SITE * V dt/d for one run (measured: 0.25 at the slow
#: end, 0.3 at 0.99 eps_c, 0.41 at 0.998 eps_c).
STEP_ERROR_PER_SITE = 0.5
#: Euler's steady state is the travelling wave with a one-sided difference of width
#: s = V dt/d in place of d/ds (the grid solver's upwind difference, mirrored), so it
#: moves the tip strain by about b s, b = d ln S/dh of the upwind grid, and V at fixed G
#: by 2 e b s, e = d ln V/d ln G (G/G0 = 1/S^2).  b measured with the grid solver: at
#: most 0.083 at L/d = 11 (c = 0.2-0.9; less below) and 0.092 at L/d = 51 (c = 0.33).
UPWIND_STEP_COEFFICIENT = 0.1
#: The slow branch, where that term can outgrow STEP_ERROR_PER_SITE: G/G0 up to this.
#: Above it e is large only near eps_c, where b -> 0 and each break's delay by up to
#: a step sets the error (-s/2 at the top).
SLOW_BRANCH_G = 0.5
#: Above this tip advance per step the step sets V (at one site per step V = d/dt) and
#: the error is no longer first order in s: no bound is stated there.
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


@functools.lru_cache(maxsize=64)
def elasticity(p: RunParams) -> float:
    """d ln V / d ln G of the steady crack at ``p.eps0`` (the exact solver); inf at or
    below the lower bound (V -> 0 there while G stays finite), 0 at and above eps_c."""
    from .starts import START_QUADRATURE, steady_speed
    from .steady import tip_strain_wh

    if p.eps0 >= p.eps_c:
        return 0.0
    c = steady_speed(p)[0]
    if not c > 0:
        return math.inf
    h = 1e-3
    dlnS = math.log(tip_strain_wh(c * (1 + h), p.n, START_QUADRATURE)
                    / tip_strain_wh(c * (1 - h), p.n, START_QUADRATURE))
    return -h / dlnS if dlnS < 0 else math.inf


def step_error_per_site(p: RunParams) -> float:
    """The coefficient C of ``|dV/V| <= C V dt/d`` for one run of ``p`` (see
    UPWIND_STEP_COEFFICIENT): STEP_ERROR_PER_SITE, or on the slow branch the larger
    2 e UPWIND_STEP_COEFFICIENT (at and below the lower bound, where no steady crack runs,
    STEP_ERROR_PER_SITE)."""
    if p.G_over_G0 > SLOW_BRANCH_G:
        return STEP_ERROR_PER_SITE
    e = elasticity(p)
    if math.isinf(e):  # at or below the lower bound: no steady crack, arrest is static
        return STEP_ERROR_PER_SITE
    return max(STEP_ERROR_PER_SITE, 2.0 * e * UPWIND_STEP_COEFFICIENT)


#: The moving window's share: a window ending ``B`` strip heights behind the tip (or
#: ``B/2`` ahead) moves the tip strain of a slow crack by about exp(-2 pi B) (the
#: steady solver truncated: 1.4e-3 at 1 L behind, 3e-4 at 0.5 L ahead, 2.5e-6 at 2 L /
#: 2 L, L/d = 11, c = 0.01), and V by 2 e times that; a window is widened until that is
#: at most this share of the preset's bound.
WINDOW_SHARE = 0.25


def window_error(window, e: float) -> float:
    """Estimated |dV/V| from the window's truncation, for a crack of elasticity ``e``."""
    return 2.0 * e * math.exp(-2.0 * math.pi * min(window.behind, 2.0 * window.ahead))


def elasticity_bound(p: RunParams) -> float:
    """An upper bound on ``elasticity(p)`` from the distance to the lower bound alone (no
    root: for a memory estimate before a job is queued): measured e (G/G_lb - 1) <= 1.5
    for G/G_lb <= 2 and e <= 3.5 in the middle of the curve, L/d = 11 ... 200."""
    from .wiener_hopf import static_tip_strain

    above = p.G_over_G0 * static_tip_strain(p.n) ** 2 - 1.0
    return 2.0 / above + 4.0 if above > 0 else math.inf


def window_for_bound(p: RunParams, acc, *, estimate: bool = False):
    """``acc`` with its window widened (behind and ahead in proportion) so that its
    truncation costs V at most WINDOW_SHARE of the bound; unchanged off the slow branch,
    for the full strip, at and below the lower bound and without a bound.  ``estimate``:
    with ``elasticity_bound`` in place of the solver's elasticity (at least as wide)."""
    w = acc.window
    if w is None or p.G_over_G0 > SLOW_BRANCH_G or not math.isfinite(acc.V_bound):
        return acc
    e = elasticity_bound(p) if estimate else elasticity(p)
    if not math.isfinite(e) or window_error(w, e) <= WINDOW_SHARE * acc.V_bound:
        return acc
    reach = math.log(2.0 * e / (WINDOW_SHARE * acc.V_bound)) / (2.0 * math.pi)
    scale = reach / min(w.behind, 2.0 * w.ahead)
    return acc.with_(window=replace(w, behind=w.behind * scale, ahead=w.ahead * scale))


#: The dtype's share: a bond's distance to threshold, (eps_c - eps0) d near eps_c, is
#: resolved to about eps(dtype) times the largest displacement eps0 L; a preset whose
#: dtype leaves more than this share of its bound there runs in float64.
PRECISION_SHARE = 0.25


def precision_error(p: RunParams, dtype) -> float:
    """Relative resolution of a bond's distance to threshold in ``dtype`` (inf at eps_c)."""
    margin = (p.eps_c - p.eps0) * p.d
    if margin <= 0:
        return math.inf
    return float(np.finfo(dtype).eps) * p.eps0 * p.L / margin


def dtype_for_bound(p: RunParams, acc):
    """``acc``, in float64 where its dtype cannot resolve the bonds' distance to threshold
    within PRECISION_SHARE of its bound (float32 within about 1e-3 of eps_c)."""
    if acc.dtype == "float64" or p.eps0 >= p.eps_c or not math.isfinite(acc.V_bound):
        return acc
    if precision_error(p, acc.np_dtype) <= PRECISION_SHARE * acc.V_bound:
        return acc
    return acc.with_(dtype="float64")


def _as_params(params) -> RunParams:
    return params if isinstance(params, RunParams) else RunParams(**params)


def is_step_limited(sites_per_step: float, acc, per_site: float = STEP_ERROR_PER_SITE) -> bool:
    """The step may set V beyond the preset's stated bound."""
    return (sites_per_step > LIMITED_SITES_PER_STEP
            or per_site * sites_per_step > acc.V_bound)


def step_bound(sites_per_step: float, per_site: float) -> float:
    """The step's bound on |dV/V|: none (inf) where the step sets V."""
    if sites_per_step > LIMITED_SITES_PER_STEP:
        return math.inf
    return per_site * sites_per_step


#: A single run plans its step error at most this share of the bound (V measured a
#: little above the planned one must not flag it).
SINGLE_RUN_SHARE = 0.7


def single_run_sites_per_step(acc, per_site: float = STEP_ERROR_PER_SITE) -> float | None:
    """The tip advance per step at which one run, without a Richardson pair (a
    live session, ``preview``), meets the preset's bound (``per_site``: the
    ``step_error_per_site`` of the point; the live explorer takes the default)."""
    if acc.sites_per_step is None:
        return None
    if per_site == STEP_ERROR_PER_SITE:
        return min(acc.sites_per_step, acc.V_bound / STEP_ERROR_PER_SITE)
    return min(acc.sites_per_step, SINGLE_RUN_SHARE * acc.V_bound / per_site)


def judge_single_run(r, acc, *, at_floor: bool = False) -> None:
    """Set the step's share of the error of one run (in place)."""
    if not (math.isfinite(r.V) and r.V > 0):
        r.sites_per_step = 0.0 if r.V == 0 else math.nan
        r.step_bound = 0.0 if r.V == 0 else math.nan
        return
    d = r.params["d"]
    per_site = step_error_per_site(_as_params(r.params))
    r.sites_per_step = r.V * r.dt / d
    r.step_bound = step_bound(r.sites_per_step, per_site)
    r.step_limited = at_floor or is_step_limited(r.sites_per_step, acc, per_site)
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
    per_site = step_error_per_site(_as_params(fine.params))
    first_order = max(corr, 0.5 * per_site * fine.sites_per_step)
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
