"""``crackscope steady``: one steady point, a curve, or the bounds at any L/d.

    crackscope steady (--V V | --G-over-G0 X | --curve | --limits)
                      [--E --eta --eps-c --d --L] [--method auto|grid|wh] [--M 4] [--json]
    crackscope steady --limits --L N [--W W --a0 A] --json

The steady solvers need no lattice (the strip is infinitely long), so only
``--limits`` takes ``--W``/``--a0``: they add the static k2 of that finite
lattice (a sparse solve, which the lattice limits of RunParams bound).
Defaults are RunParams'.  Bad input: one line on stderr, exit status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from pydantic import ValidationError


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage dump, exit code 2
        raise ValueError(message)


def _parser() -> _Parser:
    ap = _Parser(prog="crackscope steady", add_help=True)
    what = ap.add_mutually_exclusive_group()
    what.add_argument("--V", type=float, help="one steady point at this speed")
    what.add_argument("--G-over-G0", dest="G_over_G0", type=float, help="the speed at this G/G0")
    what.add_argument("--curve", action="store_true",
                      help="the V-G curve at 12 G/G0 values between the bounds")
    what.add_argument("--limits", action="store_true",
                      help="k1 (V -> 0 limit of G/G0 times L/d) and the static k2")
    for flag in ("--E", "--eta", "--eps-c", "--d", "--L"):
        ap.add_argument(flag, type=float, default=None)
    ap.add_argument("--W", type=float, default=None, help="with --limits: a finite lattice")
    ap.add_argument("--a0", type=float, default=None, help="with --limits: its initial crack")
    ap.add_argument("--method", default="auto", choices=["auto", "grid", "wh"])
    ap.add_argument("--M", type=int, default=4)
    ap.add_argument("--json", action="store_true")
    return ap


def _finite_lattice(a, n: int) -> dict:
    """k2 of the lattice of the flags (sparse equilibrium): RunParams bounds it."""
    from .cli import validation_line
    from .params import RunParams
    from .static import static_tip_stress

    values = {k: v for k, v in (("E", a.E), ("eta", a.eta), ("d", a.d), ("L", a.L),
                                ("W", a.W), ("a0", a.a0)) if v is not None}
    try:
        p = RunParams(**values, eps0=0.1)
    except ValidationError as exc:
        raise ValueError(f"--W/--a0 build a lattice: {validation_line(exc)}") from None
    r = static_tip_stress(p)
    return {"W": p.W, "a0": p.a0, "k2": r.k2, "k1": n / r.sigma_M_over_sigma0**2,
            "wall_s": r.wall_s}


def _run(a) -> dict | list:
    from .steady import Geometry, curve_G, limits, steady_curve, steady_for_G, steady_point

    if a.M < 1:
        raise ValueError("--M: must be at least 1")
    g = Geometry.physical(E=a.E, eta=a.eta, d=a.d, L=a.L)
    if (a.W is not None or a.a0 is not None) and not a.limits:
        raise ValueError("--W/--a0: only with --limits (the steady strip is infinitely long)")
    if a.limits:
        out = limits(g)
        if a.W is not None or a.a0 is not None:
            out["finite_lattice"] = _finite_lattice(a, g.n)
        return out
    if a.curve:
        return [r.to_dict() for r in steady_curve(g, G_over_G0=curve_G(g.n))]
    if a.G_over_G0 is not None:
        m = "wh" if a.method == "auto" else a.method
        return steady_for_G(g, a.G_over_G0, method=m, M=a.M).to_dict()
    if a.V is not None:
        return steady_point(g, a.V, M=a.M, method=a.method).to_dict()
    raise ValueError("give --V, --G-over-G0, --curve or --limits")


def _eps0(rows, eps_c: float | None) -> None:
    from .params import RunParams

    e = RunParams.model_fields["eps_c"].default if eps_c is None else eps_c
    if not (math.isfinite(e) and e > 0):
        raise ValueError(f"--eps-c: must be a positive number, got {e:g}")
    for r in rows:
        r["eps0"] = r["eps0_over_epsc"] * e


def _text(out) -> str:
    if "k1" in out:
        return (f"L/d = {out['L_over_d']}: k1 = {out['k1']:.10g} (limit 1 + sqrt 2 = "
                f"{out['k1_limit']:.10g}), k2 = {out['k2']:.10g} (limit {out['k2_limit']:.10g})")
    rows = out if isinstance(out, list) else [out]
    return "\n".join(f"V={r['V']} V/V0={r['V_over_V0']} G/G0={r['G_over_G0']:.6g} "
                     f"eps0/eps_c={r['eps0_over_epsc']:.6g} admissible={r['admissible']}"
                     for r in rows)


def main(argv) -> int:
    try:
        a = _parser().parse_args(list(argv))
        out = _run(a)
        if not a.limits:
            _eps0(out if isinstance(out, list) else [out], a.eps_c)
    except SystemExit as e:       # --help
        return int(e.code or 0)
    except (ValueError, TypeError) as e:
        msg = str(e).splitlines()[0] if str(e) else type(e).__name__
        print(f"crackscope steady: error: {msg}", file=sys.stderr)
        return 2
    print(json.dumps(out) if a.json else _text(out))
    return 0
