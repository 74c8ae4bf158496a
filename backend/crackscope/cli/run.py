"""``crackscope run`` (one V point) and ``crackscope static`` (the static tip stress)."""

from __future__ import annotations

import csv
import io

from .. import jsonsafe
from ..accuracy import PRESETS, START_NAMES
from . import toolkit as T


def parser(name: str) -> T.Parser:
    return run_parser() if name == "run" else static_parser()


def main(args) -> int:
    return args.command(args)


# -- run --------------------------------------------------------------------------------
def run_parser() -> T.Parser:
    ap = T.Parser("run", "Run one crack to a stop reason and report its speed V and G/G0.")
    T.add_param_flags(ap)
    ap.add_argument("--accuracy", default="standard", choices=list(PRESETS),
                    help="accuracy preset (docs/accuracy.md)")
    ap.add_argument("--start", default=None, choices=list(START_NAMES),
                    help="the initial state: homogeneous (the paper's strain, then the crack "
                         "cut), steady (the steady solver's travelling wave: no transient) "
                         "or relaxed (the static equilibrium of the cracked strip) "
                         "(default: the preset's, docs/accuracy.md)")
    ap.add_argument("--dt-frac", type=T.finite, default=None, metavar="F",
                    help="the largest step, as a fraction in (0, 1] of the stable step "
                         "(default: the preset's)")
    ap.add_argument("--fixed-step", action="store_true",
                    help="one run with the step kept at --dt-frac (default: the preset's "
                         "ceiling) instead of following the crack: no Richardson pair, for "
                         "convergence studies")
    ap.add_argument("--until-steady", type=T.finite, default=None, metavar="TOL",
                    help="stop once V is stable to this relative tolerance in (0, 1) "
                         "(default: the preset's)")
    ap.add_argument("--full-strip", action="store_true",
                    help="simulate the whole strip (no moving window)")
    ap.add_argument("--crack-layer-only", action="store_true",
                    help="only bonds of the crack layer may break")
    ap.add_argument("--history", default=None, metavar="FILE",
                    help="write the tip history x_tip(t) to FILE as CSV")
    ap.add_argument("--profile", action="store_true",
                    help="say where the wall time went (compiled sweeps, breaks, Python)")
    ap.add_argument("--json", action="store_true", help="print the result as one JSON object")
    T.add_progress_flag(ap)
    ap.set_defaults(command=cmd_run)
    return ap


def cmd_run(args) -> int:
    p = T.params_from(args)
    if args.dt_frac is not None:
        T.in_range(args.dt_frac, 0, 1, "--dt-frac")
    if args.until_steady is not None:
        T.in_range(args.until_steady, 0, 1, "--until-steady", hi_open=True)
    T.check_out_file(args.history, "--history")

    from ..accuracy import get_accuracy
    from ..run import run_point
    from ..settings import get_settings
    from ..stepper import Effects

    settings = get_settings()
    acc = get_accuracy(args.accuracy)
    if args.fixed_step:
        acc = acc.with_(sites_per_step=None, extrapolate=False)
    bar = T.Bar(f"eps0={p.eps0:g}", enabled=T.progress_on(args))
    try:
        r = run_point(p, acc, dt_frac=args.dt_frac, until_steady=args.until_steady,
                      full_strip=args.full_strip,
                      effects=Effects(all_bonds=not args.crack_layer_only), progress=bar,
                      keep_history=args.history is not None, profile=args.profile,
                      start=args.start, memory_budget=settings.memory_budget,
                      pick_threads=settings.pick_threads)
    finally:
        bar.close()
    if args.fixed_step:
        r.message = "; ".join(filter(None, [r.message, f"fixed step: one run at dt_frac "
                                            f"{acc.dt_frac if args.dt_frac is None else args.dt_frac:g}, "
                                            "no Richardson pair"]))
    if r.step_limited:
        T.say(f"crackscope run: warning: {step_warning(r.to_dict())}")
    if args.history:
        T.write_atomic(args.history, history_csv(*r.history))
    out = r.to_dict()
    print(jsonsafe.dumps(out) if args.json else summary(out))
    if r.profile is not None and not args.json:
        from ..bench import profile_line

        print(f"profile       {profile_line(r.profile)}")
    return 1 if r.stop_reason == "non_finite" else 0


def step_warning(r: dict) -> str:
    return (f"V is limited by the time step: the tip moves {r['sites_per_step']:.3g} sites per "
            f"step, {bound_words(r['step_bound'])}"
            + (f" ({r['message']})" if r.get("message") else ""))


def bound_words(step_bound) -> str:
    """The step's error bound in words: none where the step sets V (``inf``)."""
    if step_bound in ("inf", None) or step_bound == float("inf"):
        return "no error bound (the step sets V: at one site per step V = d/dt)"
    return f"estimated step error ≤ {100 * step_bound:.3g} % of V"


def history_csv(t, x) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["t", "x_tip"])
    w.writerows(zip(t.tolist(), x.tolist()))
    return buf.getvalue()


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
        f"step          {g('sites_per_step', '.3g')} sites per step, "
        f"{bound_words(r.get('step_bound'))}" + ("  STEP-LIMITED" if r.get("step_limited") else ""),
        f"wall time     {g('wall_s', '.3f')} s   accuracy {r['accuracy']}, start "
        f"{r.get('start', 'homogeneous')}",
    ])


# -- static -----------------------------------------------------------------------------
def static_parser() -> T.Parser:
    ap = T.Parser("static", "The static maximum tip stress sigma_M/sigma0 of the initial "
                            "crack and k2 (no time stepping).")
    T.add_param_flags(ap)
    ap.add_argument("--json", action="store_true", help="print the result as one JSON object")
    ap.set_defaults(command=cmd_static)
    return ap


def cmd_static(args) -> int:
    p = T.params_from(args)
    from ..static import static_tip_stress

    r = static_tip_stress(p)
    out = {"sigma_M_over_sigma0": r.sigma_M_over_sigma0, "k2": r.k2, "L_over_d": p.n,
           "wall_s": r.wall_s}
    print(jsonsafe.dumps(out) if args.json else
          f"sigma_M/sigma0 = {r.sigma_M_over_sigma0:.5g}   k2 = {r.k2:.4f}   (L/d = {p.n})")
    return 0
