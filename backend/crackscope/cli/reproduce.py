"""``crackscope reproduce``: the paper's figures and numbers beside ours (docs/reproduction.md)."""

from __future__ import annotations

from pathlib import Path

from . import toolkit as T


def parser(name: str = "reproduce") -> T.Parser:
    ap = T.Parser("reproduce", "Regenerate every figure and number of the paper beside ours "
                               "into a report folder (index.html, numbers.json, PNGs). Every "
                               "result is stored, so a rerun computes nothing.")
    ap.add_argument("--quick", action="store_true",
                    help="the quick plan: reduced sweeps and smaller strips (minutes)")
    ap.add_argument("--out", default=None, metavar="DIR",
                    help="report folder (default: reproduction, or reproduction-quick)")
    ap.add_argument("--store", default=None, metavar="PATH",
                    help="SQLite store of results (default: DIR/store.db); a shared store "
                         "reuses points across reports")
    ap.add_argument("--dask", default=None, metavar="tcp://HOST:PORT",
                    help="run on a Dask scheduler instead of a local pool")
    ap.add_argument("--workers", type=T.count, default=None,
                    help="local worker processes (default: 2), at most 256")
    ap.add_argument("--quiet", action="store_true", help="no log lines on stderr")
    return ap


def main(args) -> int:
    from ..reproduce.plan import PLANS

    plan = PLANS["quick" if args.quick else "full"]
    out = Path(args.out or ("reproduction-quick" if args.quick else "reproduction"))
    T.check_out_dir(str(out), "--out")
    if args.store:
        T.check_store(args.store, "--store")
    if args.workers is not None and args.workers > 256:
        raise T.UsageError(f"--workers: must be in 1..256, got {args.workers}")
    if args.dask is not None:
        if not args.dask.strip():
            raise T.UsageError("--dask: give a scheduler address, e.g. tcp://host:8786")
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise T.UsageError("--dask: needs the 'distributed' package") from None
    out.mkdir(parents=True, exist_ok=True)
    store = Path(args.store) if args.store else out / "store.db"
    T.check_store(str(store), "--out")

    from ..reproduce import run_reproduction
    from ..reproduce.report import markdown_table

    try:
        doc = run_reproduction(plan, out, store, dask=args.dask, workers=args.workers,
                               quiet=args.quiet)
    except OSError as exc:
        if args.dask:
            raise T.UsageError(f"--dask: cannot reach the Dask scheduler {args.dask}: "
                               f"{exc}") from None
        raise
    print(markdown_table(doc["table"]))
    print(f"checks: {doc['checks']}")
    print(f"report: {out / 'index.html'}")
    return 0
