"""``crackscope steady``: one steady point, a curve, or the bounds at any L/d.

The steady solvers need no lattice (the strip is infinitely long), so the strip is
validated by the solver's own rules (``Geometry.physical``, ``check_cost``), not by
RunParams' bead limit; only ``--limits`` with ``--W``/``--a0`` builds a lattice (the
static k2 of that finite strip, a sparse solve that RunParams bounds).
"""

from __future__ import annotations

from .. import jsonsafe
from ..params import check_scale
from . import toolkit as T

#: the strip's parameters the steady solvers use (W and a0 only with --limits)
FIELDS = ("E", "eta", "eps_c", "d", "L")


def parser(name: str = "steady") -> T.Parser:
    ap = T.Parser("steady", "The steady crack from the travelling-wave solver: G/G0 at a "
                            "speed V, the speed at a G/G0, the V-G curve, or the bounds k1 "
                            "and k2 at any L/d.")
    what = ap.add_argument_group("what to solve (give exactly one)")
    what.add_argument("--V", type=T.finite, default=None,
                      help="one steady point at this crack speed (V0 = d E/eta)")
    what.add_argument("--G-over-G0", dest="G_over_G0", type=T.finite, default=None,
                      metavar="X", help="the speed at this G/G0, between the lower bound and 1 "
                                        "(the upper bound, where V is infinite)")
    what.add_argument("--curve", action="store_true",
                      help="the V-G curve at 12 G/G0 values between the bounds")
    what.add_argument("--limits", action="store_true",
                      help="k1 (the V -> 0 limit of G/G0 times L/d) and the static k2")
    T.add_param_flags(ap, FIELDS)
    T.add_param_flags(ap, ("W", "a0"), notes={"W": "only with --limits: a finite lattice",
                                              "a0": "only with --limits: its initial crack"})
    ap.add_argument("--method", default="auto", choices=["auto", "grid", "wh"],
                    help="grid: sparse solves on sub-lattices with Richardson and an "
                         "admissibility check; wh: the exact Wiener-Hopf quadrature; auto: grid "
                         "where it fits, else wh (--G-over-G0 and --curve: auto means wh)")
    ap.add_argument("--M", type=T.count, default=4,
                    help="grid method: the coarsest sub-lattice refinement M (then 2M, 4M)")
    ap.add_argument("--json", action="store_true", help="print the result as JSON")
    return ap


SOLVER_FLAGS = {"V": "--V", "G/G0": "--G-over-G0", "M": "--M", "method": "--method"}


def _refused(exc) -> T.UsageError:
    """A SteadyInputError (field, rule) as a usage line."""
    return T.UsageError(f"{SOLVER_FLAGS.get(exc.field) or T.rename_field(exc.field)}: {exc.rule}")


def _check(args):
    """Every input checked before the solver starts; the strip's Geometry."""
    from ..steady import Geometry, SteadyInputError

    if sum([args.V is not None, args.G_over_G0 is not None, args.curve, args.limits]) != 1:
        raise T.UsageError("give exactly one of --V, --G-over-G0, --curve and --limits")
    if args.V is not None and not args.V > 0:
        raise T.UsageError(f"--V: must be positive, got {args.V:g}")
    if args.G_over_G0 is not None and not 0 < args.G_over_G0 < 1:
        raise T.UsageError(f"--G-over-G0: must be in (0, 1): at G/G0 >= 1 the speed is "
                           f"infinite, got {args.G_over_G0:g}")
    if (args.W is not None or args.a0 is not None) and not args.limits:
        raise T.UsageError("--W/--a0: only with --limits (the steady strip is infinitely long)")
    for name in (*FIELDS, "W", "a0"):
        value = getattr(args, name)
        if value is not None:
            try:
                check_scale(value)
            except ValueError as exc:
                raise T.UsageError(f"{T.param_flag(name)}: {exc}") from None
    try:
        return Geometry.physical(E=args.E, eta=args.eta, d=args.d, L=args.L)
    except SteadyInputError as exc:
        raise _refused(exc) from None


def _finite_lattice(args, n: int) -> dict:
    """k2 of the lattice of the flags (a sparse equilibrium): RunParams bounds it."""
    from ..static import static_tip_stress

    p = T.params_from(args, ("E", "eta", "d", "L", "W", "a0"), eps0=0.1)
    r = static_tip_stress(p)
    return {"W": p.W, "a0": p.a0, "k2": r.k2, "k1": n / r.sigma_M_over_sigma0**2,
            "wall_s": r.wall_s}


def main(args) -> int:
    g = _check(args)
    from ..settings import get_settings
    from ..steady import (SteadyInputError, SteadyLimits, curve_G, limits, steady_curve,
                          steady_for_G, steady_point)

    s = get_settings()
    cost = SteadyLimits(**{k: v for k, v in (("max_bytes", s.steady_max_bytes),
                                              ("max_evaluations", s.steady_max_evaluations))
                           if v is not None})
    try:
        if args.limits:
            out = limits(g)
            if args.W is not None or args.a0 is not None:
                out["finite_lattice"] = _finite_lattice(args, g.n)
        elif args.curve:
            out = [r.to_dict() for r in steady_curve(g, G_over_G0=curve_G(g.n), limits=cost)]
        elif args.G_over_G0 is not None:
            m = "wh" if args.method == "auto" else args.method
            out = steady_for_G(g, args.G_over_G0, method=m, M=args.M, limits=cost).to_dict()
        else:
            out = steady_point(g, args.V, M=args.M, method=args.method, limits=cost).to_dict()
    except SteadyInputError as exc:  # the solver's cost limits, checked before it solves
        raise _refused(exc) from None
    if not args.limits:
        from ..params import RunParams

        eps_c = args.eps_c if args.eps_c is not None else RunParams.model_fields["eps_c"].default
        for r in out if isinstance(out, list) else [out]:
            r["eps0"] = r["eps0_over_epsc"] * eps_c
    print(jsonsafe.dumps(out) if args.json else text(out))
    return 0


def text(out) -> str:
    if "k1" in out:
        return (f"L/d = {out['L_over_d']}: k1 = {out['k1']:.10g} (limit 1 + sqrt 2 = "
                f"{out['k1_limit']:.10g}), k2 = {out['k2']:.10g} (limit {out['k2_limit']:.10g})")
    rows = out if isinstance(out, list) else [out]
    return "\n".join(f"V={r['V']} V/V0={r['V_over_V0']} G/G0={r['G_over_G0']:.6g} "
                     f"eps0/eps_c={r['eps0_over_epsc']:.6g} admissible={r['admissible']}"
                     for r in rows)
