"""``crackscope bench``: kernel throughput (numba against numpy) and time to one V point."""

from __future__ import annotations

from .. import jsonsafe
from ..accuracy import PRESETS
from . import toolkit as T


def parser(name: str = "bench") -> T.Parser:
    ap = T.Parser("bench", "Measure the compiled kernel's bead-updates per second (float64, "
                           "float32, against numpy) and the wall time of one V point at the "
                           "paper's defaults. Run it on a quiet machine.")
    ap.add_argument("--presets", default=",".join(PRESETS), metavar="A,B,...",
                    help=f"accuracy presets to time a V point with, from: {', '.join(PRESETS)}")
    ap.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    return ap


def main(args) -> int:
    presets = [x.strip() for x in args.presets.split(",") if x.strip()]
    unknown = [x for x in presets if x not in PRESETS]
    if unknown:
        raise T.UsageError(f"--presets: unknown preset {unknown[0]!r}; choose from "
                           f"{', '.join(PRESETS)}")
    from ..bench import measure_all, text_report

    out = measure_all(presets)
    print(jsonsafe.dumps(out) if args.json else text_report(out))
    return 0
