"""``crackscope bench``: kernel throughput (numba against numpy) and time to one V point."""

from __future__ import annotations

from pathlib import Path

from .. import jsonsafe
from ..accuracy import PRESETS
from ..params import RunParams
from . import toolkit as T


def parser(name: str = "bench") -> T.Parser:
    ap = T.Parser("bench", "Measure the compiled kernel's bead-updates per second (float64, "
                           "float32, against numpy) and the wall time of one V point at the "
                           "paper's defaults. Run it on a quiet machine.")
    ap.add_argument("--presets", default=",".join(PRESETS), metavar="A,B,...",
                    help=f"accuracy presets to time a V point with, from: {', '.join(PRESETS)}")
    T.add_param_flags(ap, ("L", "W", "a0", "eps0"),
                      notes={"eps0": "default 0.2", "a0": "default W/4"})
    ap.add_argument("--steps", type=T.count, default=None, metavar="N",
                    help="sweeps per kernel figure (default: about 1.3e8 bead-updates)")
    ap.add_argument("--table", action="store_true",
                    help="instead: the kernel against the C loop of --anchor, float64 and "
                         "float32, both modes, at 1601 x 201 and 1601 x 801 beads")
    ap.add_argument("--anchor", default=None, metavar="FILE.c",
                    help="C source of the loop --table compares with (default: "
                         "CRACKSCOPE_ANCHOR_C; without one the table has no C column)")
    ap.add_argument("--repeat", type=T.count, default=3, metavar="N",
                    help="--table: N rounds, each measuring the C loop and our kernel "
                         "back to back; medians and the ratio's range over the rounds")
    ap.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    return ap


def main(args) -> int:
    presets = [x.strip() for x in args.presets.split(",") if x.strip()]
    unknown = [x for x in presets if x not in PRESETS]
    if unknown:
        raise T.UsageError(f"--presets: unknown preset {unknown[0]!r}; choose from "
                           f"{', '.join(PRESETS)}")
    W = args.W if args.W is not None else RunParams.model_fields["W"].default
    p = T.params_from(args, ("L", "W", "a0", "eps0"),
                      eps0=args.eps0 if args.eps0 is not None else 0.2,
                      a0=args.a0 if args.a0 is not None else W / 4)
    if args.table:
        return table(args)
    from ..bench import measure_all, text_report

    out = measure_all(presets, p, args.steps)
    print(jsonsafe.dumps(out) if args.json else text_report(out))
    return 0


def table(args) -> int:
    if args.anchor is not None and not Path(args.anchor).is_file():
        raise T.UsageError(f"--anchor: no file {args.anchor}")
    from ..anchor import AnchorUnavailable, build_anchor
    from ..bench import anchor_table, table_report
    from ..settings import get_settings

    source = args.anchor if args.anchor is not None else get_settings().anchor_c
    try:
        anchor, note = build_anchor(source), ""
    except AnchorUnavailable as e:
        anchor, note = None, str(e)
        T.say(f"crackscope bench: {note}; the table has no C column")
    try:
        out = anchor_table(anchor, repeat=args.repeat)
    finally:
        if anchor is not None:
            anchor.close()
    out["anchor"] = note or str(source)
    print(jsonsafe.dumps(out) if args.json else table_report(out, note))
    return 0
