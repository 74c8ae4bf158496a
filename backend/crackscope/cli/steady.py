"""``crackscope steady``: the travelling-wave solver (no time stepping)."""

from __future__ import annotations

from .. import jsonsafe
from . import toolkit as T

#: the strip's parameters the steady solver uses (W, a0 and eps0 play no part)
FIELDS = ("E", "eta", "eps_c", "d", "L")
CURVE_POINTS = 12


def parser(name: str = "steady") -> T.Parser:
    ap = T.Parser("steady", "The steady crack: G/G0 at a speed V, the speed at a G/G0, or "
                            "the whole V-G curve, from the travelling-wave solver.")
    what = ap.add_argument_group("what to solve (give exactly one)")
    what.add_argument("--V", type=T.finite, default=None,
                      help="crack speed, in the units of the parameters (V0 = d E/eta)")
    what.add_argument("--G-over-G0", dest="G_over_G0", type=T.finite, default=None,
                      metavar="X", help="energy release rate G/G0, between the lower bound "
                                        "and 1 (the upper bound, V = inf)")
    what.add_argument("--curve", action="store_true",
                      help=f"the V-G curve at {CURVE_POINTS} G/G0 values between the bounds")
    T.add_param_flags(ap, FIELDS)
    ap.add_argument("--method", default="auto", choices=["auto", "grid", "wh"],
                    help="grid: sparse solves on sub-lattices with Richardson and an "
                         "admissibility check; wh: exact Wiener-Hopf quadrature; auto: grid "
                         "where it fits, else wh (--G-over-G0 and --curve: auto means wh)")
    ap.add_argument("--M", type=T.count, default=4,
                    help="grid method: coarsest sub-lattice refinement M (then 2M, 4M)")
    ap.add_argument("--json", action="store_true", help="print the result as JSON")
    return ap


def steady_geometry(args):
    """The strip the solver works on, validated.

    The hook for the solver's own limits: today the strip is checked as a lattice
    (RunParams, bead limit included) although the Wiener-Hopf path builds none.
    """
    L = args.L if args.L is not None else 200.0
    return T.params_from(args, FIELDS, W=max(1600.0, 2 * L), a0=L)


def main(args) -> int:
    given = [args.V is not None, args.G_over_G0 is not None, args.curve]
    if sum(given) != 1:
        raise T.UsageError("give exactly one of --V, --G-over-G0 and --curve")
    if args.V is not None and not args.V > 0:
        raise T.UsageError(f"--V: must be positive, got {args.V:g}")
    if args.G_over_G0 is not None and not 0 < args.G_over_G0 < 1:
        raise T.UsageError(f"--G-over-G0: must be in (0, 1): at G/G0 >= 1 the speed is "
                           f"infinite, got {args.G_over_G0:g}")
    p = steady_geometry(args)

    import numpy as np

    from ..steady import limits, steady_curve, steady_for_G, steady_point

    if args.curve:
        lower = limits(p)["V_to_0"]["G_over_G0"]
        Gs = np.geomspace(lower * 1.02, 0.95, CURVE_POINTS)
        out = [r.to_dict() for r in steady_curve(p, G_over_G0=list(Gs))]
    elif args.G_over_G0 is not None:
        m = "wh" if args.method == "auto" else args.method
        out = steady_for_G(p, args.G_over_G0, method=m, M=args.M).to_dict()
    else:
        out = steady_point(p, args.V, M=args.M, method=args.method).to_dict()
    if args.json:
        print(jsonsafe.dumps(out))
        return 0
    for r in out if isinstance(out, list) else [out]:
        print(f"V={r['V']} V/V0={r['V_over_V0']} G/G0={r['G_over_G0']:.6g} "
              f"eps0/eps_c={r['eps0_over_epsc']:.6g} admissible={r['admissible']}")
    return 0
