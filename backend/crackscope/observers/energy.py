"""Energy budget: where the elastic energy of the loaded strip goes.

For a Simulation built with ``Effects(energy=True)`` the compiled loop keeps

* ``D(t)``: the cumulative viscous dissipation, summed step by step from the
  exact discrete identity (kernels.py, module doc):
  ``D_step = eta/h |du|^2 - U(du) + m/2 |dv|^2``;
* ``B(t)``: the elastic energy ``k e^2/2`` each broken bond held at the
  instant it broke (it leaves the lattice with the bond);

and the Simulation adds, where they happen (between compiled calls),

* ``W(t)``: the work of the grips when they move (an instantaneous move with
  the beads held: the change of ``U`` it makes), plus, in a moving window, the
  energy the appended columns bring in less what the dropped columns take out.

With the elastic energy ``U(t)`` and the kinetic energy ``K(t)`` (inertia)
the budget is ``U(0) + K(0) = U(t) + K(t) + D(t) + B(t) - W(t)``; it closes to
rounding (not to O(dt)), because every piece of every split step is a step of
the integrator and the identity is exact for each.

Steady state.  Far ahead of the tip the strip holds ``G = w L`` per unit
length (``w = E eps0^2/2``); far behind it holds nothing.  A crack running at
``V`` therefore releases ``G V`` per unit time, which goes to dissipation and
to the broken bonds: ``G V = dD/dt + dB/dt``.  The broken bonds' share is
``~ (G0/G)(d/L)`` (one crack-layer bond of energy ``k (eps_c d)^2/2`` per
``d`` of advance, plus any shear bonds), so ``G V = dD/dt`` up to that
lattice correction, which vanishes as ``d/L -> 0``.  ``steady_rates`` fits all
three slopes over the steady part of a run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class EnergySample:
    t: float
    x_tip: float
    U: float   # elastic energy
    K: float   # kinetic energy (0 without inertia)
    D: float   # cumulative dissipation
    B: float   # energy carried away by broken bonds
    W: float   # work of the grips (plus a moving window's exchange)

    @property
    def total(self) -> float:
        """U + K + D + B - W: constant (= U(0) + K(0)) to rounding."""
        return self.U + self.K + self.D + self.B - self.W

    def as_dict(self) -> dict:
        return dict(t=self.t, x_tip=self.x_tip, U=self.U, K=self.K, D=self.D, B=self.B,
                    W=self.W)


def sample(sim) -> EnergySample:
    """The budget of a Simulation now (it must have ``Effects(energy=True)``)."""
    if not sim.effects.energy:
        raise ValueError("the energy budget needs Effects(energy=True)")
    return EnergySample(sim.t, sim.x_tip, sim.elastic_energy, sim.kinetic_energy,
                        sim.dissipated, sim.broken_energy, sim.work)


@dataclass(frozen=True)
class SteadyRates:
    """Slopes over the steady part of a run (least squares in t)."""

    V: float          # tip speed
    GV: float         # G V: the rate at which the running crack releases energy
    dD_dt: float      # dissipation rate
    dB_dt: float      # rate of energy carried away by broken bonds
    dU_dt: float      # rate of change of the elastic (+ kinetic) energy
    t0: float
    t1: float

    @property
    def dissipation_share(self) -> float:
        """dD/dt / (G V): 1 up to the broken bonds' share ~ (G0/G)(d/L)."""
        return self.dD_dt / self.GV

    @property
    def closure(self) -> float:
        """(dD/dt + dB/dt) / (G V): 1 in steady state."""
        return (self.dD_dt + self.dB_dt) / self.GV


class EnergyBudget:
    """Observer: samples the budget of a Simulation between compiled calls."""

    def __init__(self, sim):
        if not sim.effects.energy:
            raise ValueError("the energy budget needs Effects(energy=True)")
        self.sim = sim
        self.initial = sim.energy0
        self.samples: list[EnergySample] = [sample(sim)]

    def record(self) -> EnergySample:
        s = sample(self.sim)
        self.samples.append(s)
        return s

    def run(self, *, every: int, max_steps: int, until_tip: int | None = None) -> int:
        """Advance the Simulation in batches of ``every`` steps, sampling after
        each, until ``max_steps``, the tip reaching ``until_tip`` or the far
        edge; returns the last stop code."""
        sim = self.sim
        taken, code = 0, 0
        while taken < max_steps:
            before = sim.steps
            code = sim.advance(max_steps=min(every, max_steps - taken), tip_stop=until_tip)
            taken += sim.steps - before
            self.record()
            if sim.completed or (until_tip is not None and sim.tip_count >= until_tip):
                break
            if sim.steps == before:
                break
        return code

    def arrays(self) -> dict[str, np.ndarray]:
        keys = ("t", "x_tip", "U", "K", "D", "B", "W")
        return {k: np.array([getattr(s, k) for s in self.samples]) for k in keys}

    def residual(self) -> np.ndarray:
        """(U + K + D + B - W - U(0) - K(0)) / (U(0) + K(0)) at every sample."""
        tot = np.array([s.total for s in self.samples])
        return (tot - self.initial) / self.initial

    def max_residual(self) -> float:
        return float(np.max(np.abs(self.residual())))

    def steady_rates(self, x_from: float, x_to: float) -> SteadyRates:
        """Fit the slopes while the tip runs from ``x_from`` to ``x_to``."""
        a = self.arrays()
        sel = (a["x_tip"] >= x_from) & (a["x_tip"] <= x_to)
        if sel.sum() < 3:
            raise ValueError("fewer than three samples in the steady stretch")
        t = a["t"][sel]

        def slope(y):
            return float(np.polyfit(t, y[sel], 1)[0])

        V = slope(a["x_tip"])
        return SteadyRates(V=V, GV=self.sim.p.G * V, dD_dt=slope(a["D"]), dB_dt=slope(a["B"]),
                           dU_dt=slope(a["U"] + a["K"]), t0=float(t[0]), t1=float(t[-1]))


def budget_summary(budget: EnergyBudget) -> dict:
    """Plain-data summary for results (JSON-ready)."""
    last = budget.samples[-1]
    return dict(initial=budget.initial, final=last.as_dict(),
                max_residual=budget.max_residual() if math.isfinite(budget.initial) else None,
                samples=len(budget.samples))
