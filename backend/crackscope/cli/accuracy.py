"""``crackscope accuracy``: error in V against wall time for each accuracy setting.

accuracy.csv and accuracy.json are rewritten (atomically) as each run finishes, so an
interrupted table keeps every row it finished; accuracy.md and accuracy.html follow at
the end.
"""

from __future__ import annotations

import csv
import io
import os

from .. import jsonsafe
from ..accuracy_table import EPS0, table_markdown, write_figure
from . import toolkit as T

COLUMNS = ("eps0", "setting", "V", "V_err", "rel_error", "wall_s")


def parser(name: str = "accuracy") -> T.Parser:
    ap = T.Parser("accuracy", "For a slow, a middle and a fast crack, run a ladder of time "
                              "steps and precisions and every preset, and compare each V "
                              "with the dt -> 0 Richardson extrapolation.")
    ap.add_argument("--eps0", default=",".join(map(str, EPS0)), metavar="A,B,...",
                    help="applied strains of the cracks, a comma list")
    T.add_param_flags(ap, ("L",), notes={"L": "paper: 200; a0 = 2L, W = 8L"})
    ap.add_argument("--out", default="accuracy-out", metavar="DIR",
                    help="output folder: accuracy.csv/.json (row by row), .md, .html")
    return ap


def main(args) -> int:
    try:
        eps = [T.finite(x) for x in args.eps0.split(",") if x.strip()]
    except ValueError as exc:
        raise T.UsageError(f"--eps0: {exc}") from None
    if not eps:
        raise T.UsageError("--eps0: give at least one strain")
    L = args.L if args.L is not None else 200.0
    points = [T.params_from(args, ("L",), eps0=e, a0=2 * L, W=8 * L) for e in eps]
    T.check_out_dir(args.out, "--out")
    os.makedirs(args.out, exist_ok=True)

    from ..accuracy_table import measure

    done, extrap = [], {}

    def keep(rows):
        with T.uninterrupted():
            T.write_atomic(os.path.join(args.out, "accuracy.csv"), rows_csv(rows))
            T.write_atomic(os.path.join(args.out, "accuracy.json"), rows_json(rows, extrap))

    for p in points:
        running = []
        rows, v, order = measure(p, progress=T.say,
                                 on_row=lambda row: (running.append(row), keep(done + running)))
        done += rows
        extrap[p.eps0] = (v, order)
        keep(done)
    md = table_markdown(done, extrap)
    print(md)
    T.write_atomic(os.path.join(args.out, "accuracy.md"), md + "\n")
    write_figure(done, os.path.join(args.out, "accuracy.html"))
    return 0


def rows_csv(rows) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    for r in rows:
        w.writerow(["" if v is None else v for v in jsonsafe.encode([getattr(r, c)
                                                                      for c in COLUMNS])])
    return buf.getvalue()


def rows_json(rows, extrap: dict) -> str:
    return jsonsafe.dumps({"rows": [r.__dict__ for r in rows],
                           "extrapolated": {str(k): {"V": v, "order": o}
                                            for k, (v, o) in extrap.items()}}, indent=1)
