"""The step chosen by the crack: the tip advances at most a stated fraction of a
site per step.

Forward Euler passes a break's effect to the next bond one sweep later, so a
step of ``dt`` lets the tip advance at most about one site per step: at a
fixed step a fast crack runs at ``V = d/dt`` whatever its true speed.  The
controller measures the tip speed between calls of the compiled loop and keeps
``V dt / d`` at or below ``sites_per_step`` by moving ``dt`` along a ladder of
halvings below the stable ceiling; the first rung comes from a prior for V
(the divergence ``V/V0 ~ (2/(1 - G/G0))^(1/2)`` near the upper bound, times G/G0).  Rungs
are powers of two so that runs of a Richardson pair step exactly in the ratio
of their ladders.
"""

from __future__ import annotations

import math

from .params import RunParams
from .stepper import Simulation, reduced_stable_step

#: The tip speed is measured over at least this many sites.
MEASURE_SITES = 4
#: A rung coarser is taken only when the crack would still move at most this
#: fraction of ``sites_per_step`` there (hysteresis against flip-flopping).
COARSEN_BELOW = 0.4
#: The finest rung: 2^-MAX_RUNG of the ceiling.
MAX_RUNG = 40


def prior_speed(p: RunParams) -> float:
    """A prior for the steady V: the upper bound's divergence times G/G0,
    ``(d k/eta) (G/G0) (2/(1 - G/G0))^(1/2)``, within 1 % of the steady solver
    from 0.97 eps_c up and within 20 % from G/G0 = 0.33 (L/d = 11 ... 200).  In
    the lattice's own speed unit d k/eta, which keeps the exact symmetries of
    docs/physics.md (V0 = k/eta only equals it at d = 1)."""
    g = p.G_over_G0
    if g >= 1.0:
        return math.inf
    return p.lattice_speed * g * math.sqrt(2.0 / (1.0 - g))


class StepController:
    """Keeps ``V dt/d <= sites_per_step`` for one Simulation.

    ``ceiling_hc`` is the largest reduced step (``dt k/eta``) allowed;
    ``look()`` is called between calls of the compiled loop and returns True
    when it changed the step."""

    def __init__(self, sim: Simulation, sites_per_step: float, *, dt_frac: float,
                 ceiling_hc: float | None = None, prior_V: float | None = None):
        if not sites_per_step > 0:
            raise ValueError(f"sites_per_step must be > 0, got {sites_per_step}")
        self.sim = sim
        self.c = sites_per_step
        p = sim.p
        top = dt_frac * reduced_stable_step(p, sim.effects.mass)
        self.ceiling_hc = top if ceiling_hc is None else min(top, ceiling_hc)
        self.rung = 0
        self.changed_at = 0.0     # simulated time of the last change of step
        self.changes = 0
        self.max_sites_per_step = 0.0
        if prior_V is not None and prior_V > 0:
            self.rung = self.rung_for(prior_V)
        self._apply()
        self._mark()

    # -- the ladder -----------------------------------------------------------
    def hc_at(self, rung: int) -> float:
        return self.ceiling_hc * 2.0 ** -rung

    def dt_at(self, rung: int) -> float:
        return self.hc_at(rung) * self.sim.p.eta / self.sim.p.k

    def rung_for(self, V: float) -> int:
        """The coarsest rung at which a crack at V moves at most c sites per step."""
        if not math.isfinite(V):
            return MAX_RUNG
        s = V * self.dt_at(0) / self.sim.p.d
        if s <= self.c:
            return 0
        return min(MAX_RUNG, math.ceil(math.log2(s / self.c) - 1e-12))

    @property
    def dt(self) -> float:
        return self.sim.dt

    @property
    def at_floor(self) -> bool:
        return self.rung >= MAX_RUNG

    def _apply(self) -> None:
        self.sim.set_step(self.hc_at(self.rung))

    def _mark(self) -> None:
        self._t0, self._tip0 = self.sim.t, self.sim.tip_count

    # -- control --------------------------------------------------------------
    def look(self) -> bool:
        """Measure the tip speed since the last mark and move dt if it must."""
        sim = self.sim
        sites = sim.tip_count - self._tip0
        span = sim.t - self._t0
        if span <= 0:
            return False
        if sites < MEASURE_SITES:
            # too few sites to measure V; but a stalled tip (V below (sites + 1) d/span)
            # lets the step coarsen, so that waiting for an arrest does not crawl
            V = (sites + 1) * sim.p.d / span
            if self.rung == 0 or V * sim.dt / sim.p.d >= COARSEN_BELOW * self.c:
                return False
        else:
            V = sites * sim.p.d / span
        s = V * sim.dt / sim.p.d
        self.max_sites_per_step = max(self.max_sites_per_step, s)
        want = self.rung
        if s > self.c:
            want = self.rung_for(V)
        elif self.rung > 0 and s < COARSEN_BELOW * self.c:
            want = max(self.rung_for(V), self.rung - 1)
        self._mark()
        if want == self.rung:
            return False
        self.rung = want
        self._apply()
        self.changed_at = sim.t
        self.changes += 1
        return True

    def expect(self, V: float) -> bool:
        """A sudden change (a new eps0): take at once the rung a crack at V needs,
        if it is finer than the present one."""
        want = max(self.rung, self.rung_for(V))
        self._mark()
        if want == self.rung:
            return False
        self.rung = want
        self._apply()
        self.changed_at = self.sim.t
        self.changes += 1
        return True
