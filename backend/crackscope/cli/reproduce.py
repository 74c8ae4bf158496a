"""``crackscope reproduce``: the paper's figures and numbers beside ours (docs/reproduction.md)."""

from __future__ import annotations

import os
import time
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
    ap.add_argument("--only", default=None, metavar="NAME[,NAME]",
                    help="only these figures or table rows (fig1 ... fig5, nu, inertia, upper, "
                         "k1, k2, ...); the report holds just them")
    ap.add_argument("--quiet", action="store_true", help="no log lines on stderr")
    return ap


def process_start() -> float:
    """``time.monotonic()`` when this process started (Linux; else now): the run's clock
    then includes Python's start-up, as a shell's ``time`` does."""
    try:
        ticks = int(Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()[19])
        uptime = float(Path("/proc/uptime").read_text().split()[0])
        return time.monotonic() - max(0.0, uptime - ticks / os.sysconf("SC_CLK_TCK"))
    except (OSError, ValueError, IndexError):
        return time.monotonic()


def _only(text: str | None) -> list[str] | None:
    from ..reproduce import selections

    if text is None:
        return None
    names = [n.strip() for n in text.split(",") if n.strip()]
    valid = selections()
    bad = [n for n in names if n not in valid] or ([] if names else [text])
    if bad:
        raise T.UsageError(f"--only: unknown name {bad[0]!r}; valid: {', '.join(valid)}")
    return names


def main(args) -> int:
    from ..reproduce.plan import PLANS

    started = process_start()
    only = _only(args.only)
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
                               quiet=args.quiet, only=only, started=started)
    except OSError as exc:
        if args.dask:
            raise T.UsageError(f"--dask: cannot reach the Dask scheduler {args.dask}: "
                               f"{exc}") from None
        raise
    if doc["table"]:
        print(markdown_table(doc["table"]))
        print(f"checks: {doc['checks']}")
    else:
        print(f"no row of the table comes from {', '.join(only or [])}")
    meta = doc["meta"]
    print(f"report: {out / 'index.html'} ({meta['wall_s']:.1f} s from the start; computed "
          f"{meta['points']['computed']} of {meta['points']['total']} V-G points and "
          f"{meta['tasks']['computed']} of {meta['tasks']['total']} tasks, the rest from "
          f"the store {store})")
    return 0
