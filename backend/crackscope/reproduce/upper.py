"""The upper bound: V diverges as G/G0 -> 1.

The exact solver gives 1 - G/G0 = A/c^2 + ... at large c = V/V0 (d = 1), A -> 2:
V/V0 ~ (A/(1 - G/G0))^(1/2), a square-root divergence at G/G0 = 1."""

from __future__ import annotations

from .plan import strip

C_HIGH = [10.0, 30.0, 100.0]  # beyond ~100, 1 - G/G0 < 1e-5 is below the quadrature's accuracy


def tasks(ctx):
    return [("steady_curve", {"n": ctx.plan.n, "c": C_HIGH})]


def build(ctx):
    pl = ctx.plan
    r = ctx.tasks(tasks(ctx))[0]
    A = [c * c * (1 - g) for c, g in zip(r["c"], r["G_over_G0"])]
    # the time-stepped runs closest to the bound, and one at eps0 = eps_c
    from ..run import run_point

    inst = run_point(strip(pl.L, eps0=0.35)).stop_reason
    return [], {"G_over_G0_at_c": dict(zip([f"{c:g}" for c in r["c"]], r["G_over_G0"])),
                "A_c2_times_1_minus_G": A, "A": A[-1], "eps0_eq_eps_c": inst,
                "upper_bound_G_over_G0": 1.0}
