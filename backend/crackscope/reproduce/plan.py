"""What a reproduction computes: the full plan (the paper's strips) and --quick.

Geometry: the paper's (W, a0) = (1600, 400) at L = 200 is W = 8L, a0 = 2L; we keep
those ratios at every L (the time-stepped runs use the moving window, so W only
matters for the static solves).  Time-stepped V points use the ``standard``
preset (float64, dt = 0.5 x the Euler limit, moving window, V stable to 0.3 %).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..params import RunParams

PAPER = {"E": 100.0, "eta": 80.0, "eps_c": 0.35, "d": 1.0}


def strip(L: float, d: float = 1.0, **kw) -> RunParams:
    return RunParams(**{**PAPER, "d": d, "L": L, "W": 8 * L, "a0": 2 * L, "eps0": 0.1, **kw})


def eps0_for(G: float, eps_c: float) -> float:
    """eps0 giving G/G0 = G, rounded (12 digits) so that equal points have equal keys."""
    return float(f"{eps_c * G ** 0.5:.12g}")


def regime_G(k1: float, n: int, points: int = 7, lo_factor: float = 3.0, hi: float = 0.5):
    """The scaling regime's G/G0 grid (docs/steady.md): 3 G_lb .. 0.5, log-spaced."""
    return [float(f"{g:.12g}") for g in np.geomspace(lo_factor * k1 / n, hi, points)]


@dataclass(frozen=True)
class Plan:
    name: str
    L: float                                  # the base strip (d = 1)
    fig1_eps0: tuple = (0.14, 0.18, 0.30)
    fig1_inset: float = 0.18
    fig2_eps0: tuple = (0.070, 0.20, 0.345)
    fig2_advance_L: tuple = (0.5, 1.0, 2.0)   # the crack runs this many L before the capture
    base_extra_G: tuple = (0.7, 0.85)         # beyond the regime grid
    base_skip: int = 0                        # regime points left out of time stepping (slowest)
    variants: dict = field(default_factory=lambda: {
        "eps_c": (0.25, 0.45), "E": (50.0, 200.0), "eta": (40.0, 160.0)})
    variant_G: tuple = (0.3, 0.7)
    fig4_L: tuple = ()                        # L at d = 1 (besides the base)
    fig4_d: tuple = ()                        # d at the base L (besides d = 1)
    fig4_G: tuple = (0.2, 0.4, 0.7)
    fig4_G_big: tuple = (0.7,)                # for strips with L/d >= fig4_big_n
    fig4_big_n: int = 10**9
    static_n: tuple = (10, 20, 50, 100)
    exact_n: tuple = (10, 20, 50, 100, 200, 400, 800, 1600)
    k1_n: int = 50
    k1_rounds: int = 4
    exponent_n: tuple = (100, 200, 400)
    beyond_n: tuple = ()
    limits_n: tuple = (10, 100, 1000, 10**4, 10**5, 10**6, 10**7, 10**8)   # k1, k2 ladder
    ts_exponent_n: tuple = ()                 # L/d where time stepping checks nu too
    check_n: int = 0                          # L/d of the time-stepped cross-check (0: none)
    check_points: tuple = ()                  # (G/G0, dt_fracs): two dt_fracs are extrapolated
    inertia_L: float = 50.0
    inertia_mass: tuple = (16.0, 256.0)       # wave speeds d sqrt(k/m) = 2 V0, V0/2
    inertia_G: tuple = (0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99)
    curve_n: tuple = (25, 50, 100, 200, 400, 800, 1600)
    upper_G: tuple = (0.9, 0.95, 0.98, 0.99, 0.996)  # time stepping near the upper bound
    thin_strip_n: tuple = (100, 400, 10**4)    # nu by both windows (thinstrip.py)
    workers: int = 2

    @property
    def n(self) -> int:
        return int(round(self.L))


QUICK = Plan(
    name="quick", L=50.0,
    # at L/d = 50 the lower bound is G/G0 = 0.048: the paper's slow eps0 = 0.07
    # (G/G0 = 0.04, 3.3 x its bound at L/d = 200) is arrested here; 0.139 is 3.3 x
    fig1_eps0=(0.14, 0.18, 0.30), fig2_eps0=(0.139, 0.20, 0.345),
    variant_G=(0.3, 0.7), fig4_L=(25.0, 100.0), fig4_d=(0.5, 2.0),
    fig4_G=(0.3, 0.7), fig4_G_big=(0.7,),
    static_n=(10, 20, 50, 100), k1_n=50, k1_rounds=4,
    exponent_n=(100, 200, 400), beyond_n=(10**5,), ts_exponent_n=(50,),
    inertia_G=(0.3, 0.5, 0.8, 0.95, 0.99), curve_n=(25, 50, 100, 200, 400),
)

FULL = Plan(
    name="full", L=200.0,
    fig1_eps0=(0.14, 0.18, 0.30), fig2_eps0=(0.070, 0.20, 0.345), fig2_advance_L=(0.25, 1.0, 2.0),
    base_skip=2, variant_G=(0.3, 0.7),
    fig4_L=(50.0, 100.0, 400.0), fig4_d=(0.5, 2.0, 4.0), fig4_G=(0.15, 0.3, 0.5, 0.7),
    fig4_G_big=(0.7,), fig4_big_n=400,
    static_n=(10, 20, 50, 100, 200), k1_n=100, k1_rounds=4,
    exponent_n=(100, 200, 400), ts_exponent_n=(100, 200),
    beyond_n=(800, 1600, 3200, 10**4, 31623, 10**5, 10**6, 10**7, 10**8),
    check_n=800, check_points=((0.3, (0.5, 0.25)), (0.5, (0.5,))),
    thin_strip_n=(100, 200, 400, 10**3, 10**4, 10**5, 10**6, 10**7, 10**8),
)



#: A toy reproduction for the default test suite (seconds): every piece, tiny strips.
TINY = Plan(
    name="tiny", L=16.0, fig1_eps0=(0.25, 0.3), fig1_inset=0.25,
    fig2_eps0=(0.25, 0.3, 0.345), fig2_advance_L=(0.5, 0.5, 0.5), base_extra_G=(0.7,),
    variants={"eps_c": (0.45,), "E": (200.0,), "eta": (40.0,)}, variant_G=(0.5,),
    fig4_L=(12.0,), fig4_d=(2.0,), fig4_G=(0.7,), fig4_G_big=(0.7,),
    static_n=(8, 24, 32), exact_n=(8, 16, 32), k1_n=16, k1_rounds=2, exponent_n=(40,),
    limits_n=(10, 1000),
    ts_exponent_n=(), inertia_L=16.0, inertia_mass=(16.0,), inertia_G=(0.5, 0.9),
    curve_n=(16,), upper_G=(0.9, 0.99), thin_strip_n=(40,),
)
PLANS = {"quick": QUICK, "full": FULL, "tiny": TINY}


def describe(pl: Plan) -> str:
    """What a plan computes, in one line for the report's first screen."""
    inv = lambda ns: ", ".join(f"1/{n}" for n in ns)  # noqa: E731
    fig4 = ", ".join([f"L = {L:g} (d = 1)" for L in pl.fig4_L]
                     + [f"d = {d:g} (L = {pl.L:g})" for d in pl.fig4_d])
    parts = [f"base strip L/d = {pl.n} (the paper's 200), W = 8L, a0 = 2L",
             f"Fig. 3 at G/G0 = {', '.join(f'{g:g}' for g in pl.variant_G)} per variant",
             f"Fig. 4 also at {fig4}" if fig4 else "",
             f"k1 by bisection at L/d = {pl.k1_n} ({pl.k1_rounds} rounds)",
             f"nu by the exact solver at d/L = {inv((*pl.exponent_n, *pl.beyond_n))}",
             f"nu by time stepping at d/L = {inv(pl.ts_exponent_n)}" if pl.ts_exponent_n else "",
             f"a time-stepped cross-check at d/L = 1/{pl.check_n}" if pl.check_n else "",
             f"inertia at L/d = {pl.inertia_L:g} (m = "
             f"{', '.join(f'{m:g}' for m in pl.inertia_mass)})"]
    return "; ".join(p for p in parts if p)
