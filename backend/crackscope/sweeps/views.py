"""The JSON view of a job (REST and CLI) and its results as flat rows and CSV."""

from __future__ import annotations

import csv
import io
from typing import TYPE_CHECKING

from .spec import SWEEPABLE
from .store import Store

if TYPE_CHECKING:
    from .jobs import JobRunner

RESULT_KEYS = ("V", "V_err", "G_over_G0", "V_over_V0", "stop_reason", "wall_s", "steps",
               "sim_time", "breaks_stretch", "breaks_shear", "message", "step_limited",
               "step_bound", "sites_per_step", "breaks_off_line")


def point_view(p: dict, running: dict) -> dict:
    r = p["result"]
    if r is not None:
        status = "done"
    elif p["error"]:
        status = "failed"
    elif p["idx"] in running:
        status = "running"
    else:
        status = "pending"
    out = {"index": p["idx"], "value": p["value"], "status": status, "key": p["point_key"],
           "params": p["params"], "attempts": p["attempts"], "computed_at": p["computed_at"],
           "error": p["error"]}
    if status == "running":
        out["progress"] = running.get(p["idx"])
    if r is not None:
        out["result"] = {k: r.get(k) for k in RESULT_KEYS}
    return out


def job_view(store: Store, runner: JobRunner | None, job: dict, *, points: bool = True) -> dict:
    """The job with its progress; ``points``: each point too (else only their counts,
    one aggregate query: a list's cost follows its length, not its jobs' sizes)."""
    running = runner.running_points(job["id"]) if runner is not None else {}
    if points:
        views = [point_view(p, running) for p in store.job_points(job["id"])]
        total = len(views)
        done = sum(v["status"] == "done" for v in views)
        failed = sum(v["status"] == "failed" for v in views)
        moving = [v.get("progress") or 0.0 for v in views if v["status"] == "running"]
    else:
        counts = store.point_counts(job["id"])
        total, done, failed = counts["total"], counts["done"], counts["failed"]
        moving = [f or 0.0 for f in running.values()]
    out = {
        "id": job["id"], "name": job["name"], "status": job["status"],
        "created_at": job["created_at"], "started_at": job["started_at"],
        "finished_at": job["finished_at"], "error": job["error"],
        "spec": job["spec"],
        "progress": {"total": total, "done": done, "failed": failed, "running": len(moving),
                     "fraction": (done + failed + sum(moving)) / total if total else 1.0},
    }
    if points:
        out["points"] = views
    return out


CSV_COLUMNS = ("index", "param", "value", "status", *SWEEPABLE, "accuracy", "G_over_G0", "V",
               "V_err", "V_over_V0", "stop_reason", "wall_s", "steps", "step_limited", "message",
               "error", "key")


def results_rows(view: dict) -> list[dict]:
    """One flat row per point of a job view (CSV, JSON)."""
    spec = view["spec"]
    rows = []
    for p in view["points"]:
        r = p.get("result") or {}
        row = {"index": p["index"], "param": spec.get("param"), "value": p["value"],
               "status": p["status"], **p["params"], "accuracy": spec.get("accuracy"),
               "G_over_G0": r.get("G_over_G0"), "V": r.get("V"), "V_err": r.get("V_err"),
               "V_over_V0": r.get("V_over_V0"), "stop_reason": r.get("stop_reason"),
               "wall_s": r.get("wall_s"), "steps": r.get("steps"),
               "step_limited": r.get("step_limited"), "message": r.get("message") or "", "error": p.get("error") or "",
               "key": p["key"]}
        rows.append(row)
    return rows


def results_csv(view: dict) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=CSV_COLUMNS, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for row in results_rows(view):
        w.writerow({k: ("" if v is None else v) for k, v in row.items()})
    return buf.getvalue()
