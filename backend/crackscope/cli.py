"""crackscope command line: serve | run | static | steady | sweep | bench | accuracy | reproduce.

Bad input exits with status 2 and one line on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import csv
import importlib
import json
import sys
import time

from pydantic import ValidationError

PARAM_FLAGS = {  # flag -> RunParams field
    "--E": "E", "--eta": "eta", "--eps-c": "eps_c", "--d": "d",
    "--L": "L", "--W": "W", "--a0": "a0",
}


class UsageError(Exception):
    """Bad input: reported as one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, as argparse does but without usage
        raise UsageError(message)


def add_param_flags(ap: argparse.ArgumentParser, *, eps0: bool = True) -> None:
    for flag, field in PARAM_FLAGS.items():
        ap.add_argument(flag, type=float, dest=field, default=None)
    if eps0:
        ap.add_argument("--eps0", type=float, default=None)


def params_from(args, **extra):
    """RunParams from parsed flags; a ValidationError becomes one clear line."""
    from .params import RunParams

    values = {f: getattr(args, f) for f in PARAM_FLAGS.values() if getattr(args, f, None) is not None}
    if getattr(args, "eps0", None) is not None:
        values["eps0"] = args.eps0
    values.update(extra)
    try:
        return RunParams(**values)
    except ValidationError as exc:
        raise UsageError(validation_line(exc)) from None


def validation_line(exc: ValidationError) -> str:
    parts = []
    for err in exc.errors():
        where = ".".join(str(x) for x in err.get("loc", ()))
        msg = err["msg"].removeprefix("Value error, ")
        parts.append(f"{where}: {msg}" if where else msg)
    return "; ".join(parts)


class Progress:
    """A one-line progress bar on stderr, shown only for runs longer than ~1.5 s."""

    def __init__(self, label: str, enabled: bool = True):
        self.label, self.enabled, self.t0, self.shown = label, enabled, time.monotonic(), False

    def __call__(self, fraction: float) -> None:
        if not self.enabled or (not self.shown and time.monotonic() - self.t0 < 1.5):
            return
        self.shown = True
        n = int(30 * min(max(fraction, 0.0), 1.0))
        sys.stderr.write(f"\r{self.label} [{'#' * n}{'.' * (30 - n)}] {100 * fraction:5.1f}%")
        sys.stderr.flush()

    def close(self) -> None:
        if self.shown:
            sys.stderr.write("\n")


# -- run ------------------------------------------------------------------------
def cmd_run(argv) -> int:
    ap = _Parser(prog="crackscope run", description="one crack-speed point")
    add_param_flags(ap)
    ap.add_argument("--accuracy", default="standard")
    ap.add_argument("--dt-frac", type=float, default=None,
                    help="the largest step, as a fraction of the stable step")
    ap.add_argument("--fixed-step", action="store_true",
                    help="keep the step at --dt-frac instead of following the crack")
    ap.add_argument("--until-steady", type=float, default=None, metavar="TOL")
    ap.add_argument("--full-strip", action="store_true", help="no moving window")
    ap.add_argument("--crack-layer-only", action="store_true",
                    help="only crack-layer bonds may break")
    ap.add_argument("--history", default=None, metavar="FILE", help="write x_tip(t) as CSV")
    ap.add_argument("--profile", action="store_true",
                    help="where the wall time went (compiled sweeps, breaks, Python)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    from .accuracy import get_accuracy
    from .run import run_point
    from .stepper import Effects

    p = params_from(args)
    try:
        acc = get_accuracy(args.accuracy)
    except ValueError as exc:
        raise UsageError(f"--accuracy: {exc}") from None
    if args.dt_frac is not None and not 0 < args.dt_frac <= 1:
        raise UsageError(f"--dt-frac: must be in (0, 1], got {args.dt_frac:g}")
    if args.until_steady is not None and not 0 < args.until_steady < 1:
        raise UsageError(f"--until-steady: must be in (0, 1), got {args.until_steady:g}")
    if args.fixed_step:
        acc = acc.with_(sites_per_step=None)
    bar = Progress(f"eps0={p.eps0:g}", enabled=not args.json)
    effects = Effects(all_bonds=not args.crack_layer_only)
    r = run_point(p, acc, dt_frac=args.dt_frac, until_steady=args.until_steady,
                  full_strip=args.full_strip, effects=effects, progress=bar,
                  keep_history=args.history is not None, profile=args.profile)
    bar.close()
    if r.step_limited:
        print(f"crackscope run: warning: {step_warning(r.to_dict())}", file=sys.stderr)
    if args.history:
        write_history(args.history, *r.history)
    out = r.to_dict()
    if args.json:
        print(json.dumps(out))
    else:
        print(summary(out))
        if r.profile is not None:
            from .bench import profile_line

            print(f"profile       {profile_line(r.profile)}")
    return 1 if r.stop_reason == "non_finite" else 0


def step_warning(r: dict) -> str:
    return (f"V is limited by the time step: the tip moves {r['sites_per_step']:.3g} sites per "
            f"step, estimated step error {100 * r['step_bound']:.3g} % of V"
            + (f" ({r['message']})" if r.get("message") else ""))


def write_history(path: str, t, x) -> None:
    tmp = f"{path}.tmp"
    with open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t", "x_tip"])
        w.writerows(zip(t.tolist(), x.tolist()))
    import os

    os.replace(tmp, path)


def summary(r: dict) -> str:
    def g(key, fmt=".5g"):
        v = r.get(key)
        return "—" if v is None else format(v, fmt) if isinstance(v, (int, float)) else str(v)

    return "\n".join([
        f"stop reason   {r['stop_reason']}" + (f"  ({r['message']})" if r.get("message") else ""),
        f"V             {g('V')} ± {g('V_err', '.2g')}   (V/V0 = {g('V_over_V0')})",
        f"G/G0          {g('G_over_G0')}   (G = {g('G')}, G0 = {g('G0')})",
        f"breaks        {r['breaks_stretch']} stretch, {r['breaks_shear']} shear",
        f"steps         {r['steps']}  (dt = {g('dt')}, simulated time {g('sim_time')})",
        f"step          {g('sites_per_step', '.3g')} sites per step, step error ≤ "
        f"{g('step_bound', '.2%')}" + ("  STEP-LIMITED" if r.get("step_limited") else ""),
        f"wall time     {g('wall_s', '.3f')} s   accuracy {r['accuracy']}",
    ])


# -- static ---------------------------------------------------------------------
def cmd_static(argv) -> int:
    ap = _Parser(prog="crackscope static", description="static maximum tip stress")
    add_param_flags(ap)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    from .static import static_tip_stress

    p = params_from(args)
    r = static_tip_stress(p)
    out = {"sigma_M_over_sigma0": r.sigma_M_over_sigma0, "k2": r.k2, "L_over_d": p.n,
           "wall_s": r.wall_s}
    print(json.dumps(out) if args.json else
          f"sigma_M/sigma0 = {r.sigma_M_over_sigma0:.5g}   k2 = {r.k2:.4f}   (L/d = {p.n})")
    return 0


# -- serve ----------------------------------------------------------------------
def cmd_serve(argv) -> int:
    ap = _Parser(prog="crackscope serve", description="the web explorer")
    ap.add_argument("--host", default=None)
    ap.add_argument("--port", type=int, default=None)
    args = ap.parse_args(argv)
    if args.port is not None and not 0 < args.port < 65536:
        raise UsageError(f"--port: must be in 1..65535, got {args.port}")
    from .api.server import serve

    serve(args.host, args.port)
    return 0


DELEGATED = {  # subcommand -> (module, function taking argv and returning an exit code)
    "steady": ("crackscope.steady", "steady_cli_main"),
    "sweep": ("crackscope.sweeps.cli", "sweep_main"),
    "bench": ("crackscope.bench", "bench_main"),
    "accuracy": ("crackscope.accuracy_table", "accuracy_main"),
    "reproduce": ("crackscope.reproduce", "reproduce_main"),
}
COMMANDS = {"run": cmd_run, "static": cmd_static, "serve": cmd_serve}


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    names = sorted([*COMMANDS, *DELEGATED])
    if not argv or argv[0] in ("-h", "--help"):
        print(f"usage: crackscope {{{','.join(names)}}} ...   (crackscope COMMAND --help)")
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    try:
        if name in COMMANDS:
            return COMMANDS[name](rest)
        if name in DELEGATED:
            module, func = DELEGATED[name]
            return getattr(importlib.import_module(module), func)(rest)
        raise UsageError(f"unknown command {name!r}; choose from {', '.join(names)}")
    except UsageError as exc:
        print(f"crackscope {name}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
