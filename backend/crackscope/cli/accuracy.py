"""``crackscope accuracy``: each preset's error in V against the exact steady solver.

accuracy.md, accuracy.csv and accuracy.json are replaced whole as each run finishes
(Ctrl-C waits until the three are written), so an interrupted ladder keeps every row
it finished.
"""

from __future__ import annotations

import os
import time

from ..accuracy_table import LADDERS
from . import toolkit as T


def parser(name: str = "accuracy") -> T.Parser:
    ladders = "; ".join(f"{k}: L = {', '.join(f'{L:g}' for L in (v.L, *v.more_L))}, "
                        + (f"G/G_lb - 1 = {', '.join(map(str, v.above_lower_bound))} and "
                           if v.above_lower_bound else "")
                        + f"eps0/eps_c = {', '.join(map(str, v.ratios))} "
                        f"(about {T.duration(v.expected_s)} on two cores)"
                        for k, v in LADDERS.items())
    ap = T.Parser("accuracy", "Run every accuracy preset and fixed-step settings along the V-G "
                              "curve and compare each V with the exact steady solver.")
    ap.add_argument("--ladder", choices=list(LADDERS), default="quick",
                    help=f"which strip and strains: {ladders}")
    ap.add_argument("--out", default="accuracy-out", metavar="DIR",
                    help="output folder: accuracy.md, accuracy.csv, accuracy.json")
    return ap


def main(args) -> int:
    T.check_out_dir(args.out, "--out")
    from ..accuracy_table import line, measure, settings, table_markdown, write_outputs

    ladder = LADDERS[args.ladder]
    n = len(ladder.points()) * len(settings(ladder))
    T.say(f"crackscope accuracy: {n} runs ({args.ladder} ladder), expected "
          f"about {T.duration(ladder.expected_s)} on two cores; results in {args.out}/")
    os.makedirs(args.out, exist_ok=True)
    rows = []
    t0 = time.perf_counter()

    def keep(complete: bool) -> None:
        with T.uninterrupted():
            write_outputs(rows, ladder, args.out, complete=complete)

    def done(row) -> None:
        rows.append(row)
        T.say(f"  [{len(rows)}/{n}] {line(row)}")
        keep(complete=False)

    try:
        measure(ladder, done=done)
    except KeyboardInterrupt:
        keep(complete=False)
        raise KeyboardInterrupt(f"{len(rows)} of {n} rows kept in {args.out}/") from None
    keep(complete=True)
    print(table_markdown(rows, ladder))
    T.say(f"{n} runs in {time.perf_counter() - t0:.0f} s")
    return 0
