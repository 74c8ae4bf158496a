"""``crackscope jobs``: the sweep jobs a store holds (the server's and ``crackscope sweep``'s),
newest first, and one job's results exported as ``crackscope sweep`` writes them."""

from __future__ import annotations

import time
from pathlib import Path

from .. import jsonsafe
from . import toolkit as T

STATUSES = ("queued", "running", "done", "failed", "cancelled")


def parser(name: str = "jobs") -> T.Parser:
    ap = T.Parser("jobs", "List the sweep jobs of a store, or export one job's results.")
    ap.add_argument("--db", default=None, metavar="PATH",
                    help="the SQLite store (default: CRACKSCOPE_DB_PATH, else "
                         ".crackscope/crackscope.db)")
    ap.add_argument("--status", choices=STATUSES, default=None, help="only jobs in this state")
    ap.add_argument("--limit", type=T.count, default=20, help="at most this many jobs")
    ap.add_argument("--json", action="store_true", help="the list as JSON")
    ap.add_argument("--export", default=None, metavar="JOB_ID",
                    help="write this job's sweep.csv, sweep.json and sweep.html into --out")
    ap.add_argument("--out", default=None, metavar="DIR",
                    help="folder of --export (default: jobs-out/JOB_ID)")
    return ap


def main(args) -> int:
    from ..settings import get_settings

    db = Path(args.db or get_settings().db_path)
    if not db.is_file():
        raise T.UsageError(f"--db: no store at {db} (crackscope sweep and crackscope serve "
                           "make one)")
    T.check_store(str(db), "--db")
    if args.out is not None and args.export is None:
        raise T.UsageError("--out: goes with --export JOB_ID")
    out = Path(args.out or f"jobs-out/{args.export}") if args.export else None
    T.check_out_dir(str(out) if out else None, "--out")
    from ..sweeps.store import Store

    store = Store(db)
    try:
        if args.export:
            return export(store, args.export, out)
        jobs = [summary(store, j) for j in store.jobs(limit=args.limit, status=args.status)]
    finally:
        store.close()
    print(jsonsafe.dumps(jobs, indent=1) if args.json else table(jobs, db))
    return 0


def summary(store, job: dict) -> dict:
    counts = store.point_counts(job["id"])
    return {"id": job["id"], "name": job["name"], "status": job["status"],
            "points": counts, "created_at": job["created_at"],
            "finished_at": job["finished_at"]}


def table(jobs: list[dict], db: Path) -> str:
    if not jobs:
        return f"no jobs in {db}"
    head = f"{'id':<34} {'status':<10} {'points':>9}  {'created':<17} name"
    rows = [f"{j['id']:<34} {j['status']:<10} {_points(j['points']):>9}  "
            f"{_when(j['created_at']):<17} {j['name'] or ''}" for j in jobs]
    return "\n".join([head, *rows])


def _points(counts: dict) -> str:
    failed = f", {counts['failed']} failed" if counts["failed"] else ""
    return f"{counts['done']}/{counts['total']}{failed}"


def _when(t) -> str:
    return time.strftime("%Y-%m-%d %H:%M", time.localtime(t)) if t else "-"


def export(store, job_id: str, out: Path) -> int:
    from ..sweeps.views import job_view
    from .sweep_report import write_outputs

    job = store.job(job_id)
    if job is None:
        raise T.UsageError(f"--export: no job {job_id!r} in the store (crackscope jobs lists them)")
    for path in write_outputs(job_view(store, None, job), out):
        print(path)
    return 0
