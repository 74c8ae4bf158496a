"""The SQLite store of sweep jobs and computed points (stdlib sqlite3, WAL mode).

Tables (``schema.py``, which also migrates an older store):

``points``
    one row per distinct point (key = SHA-256 of parameters, accuracy, code version):
    the result JSON once computed, ``attempts`` (dispatches), ``computations`` (results
    written: never more than 1) and ``computed_at``. This is the cache that serves an
    identical point without recomputing it, across jobs, clients and restarts.
``jobs``
    one row per job (id = hash of its point keys and its owner): spec, status,
    timestamps, ``owner`` (the hash of the submitting client's secret token).
``job_points``
    the job's ordered points (job id, index, point key), a per-job error for a point
    that failed and ``failures``, its failed attempts in this job.

Every change is one transaction (``BEGIN IMMEDIATE`` ... ``COMMIT``): a job is written
with all its points or not at all, a result at most once (``... WHERE result IS NULL``).
One connection per store, guarded by a lock (the API's event loop and the runner share it).
"""

from __future__ import annotations

import json
import sqlite3
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from .. import jsonsafe
from .retention import QueueFull, check_room, prune  # noqa: F401 (QueueFull: re-exported)
from .schema import migrate

STATUSES = ("queued", "running", "done", "failed", "cancelled")
ACTIVE = ("queued", "running")
ENDED = ("done", "failed", "cancelled")

@dataclass
class NewPoint:
    key: str
    params: dict
    value: float


class Store:
    def __init__(self, path: str | Path, keep_ended: int | None = None):
        self.path = Path(path)
        self.keep_ended = keep_ended  # ended jobs kept (None: all)
        if str(path) != ":memory:":
            self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = threading.RLock()
        self._db = sqlite3.connect(str(path), check_same_thread=False, isolation_level=None,
                                   timeout=30.0)
        self._db.row_factory = sqlite3.Row
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=NORMAL")
        self._db.execute("PRAGMA foreign_keys=ON")
        try:
            with self.tx() as db:
                migrate(db)
            self.check()
        except BaseException:
            self._db.close()
            raise

    def check(self) -> None:
        """Raise sqlite3.DatabaseError unless every page of the store reads back."""
        (verdict,) = self._q("PRAGMA quick_check(1)")[0]
        if verdict != "ok":
            raise sqlite3.DatabaseError(f"database disk image is malformed ({verdict})")

    def close(self) -> None:
        with self._lock:
            self._db.close()

    @contextmanager
    def tx(self):
        """One write transaction: everything inside commits together or not at all."""
        with self._lock:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                yield self._db
            except BaseException:
                self._db.execute("ROLLBACK")
                raise
            else:
                self._db.execute("COMMIT")

    def _q(self, sql: str, args=()) -> list[sqlite3.Row]:
        with self._lock:
            return self._db.execute(sql, args).fetchall()

    # -- jobs ----------------------------------------------------------------
    def create_job(self, job_id: str, spec: dict, name: str | None, accuracy: str,
                   code_version: str, points: list[NewPoint], *,
                   max_active: int | None = None, owner: str | None = None,
                   spec_hash: str | None = None, submitter: str | None = None,
                   max_per_submitter: int | None = None,
                   max_per_owner: int | None = None) -> tuple[dict, bool]:
        """Insert a job and its points in one transaction; (job, created).

        An identical job that exists already is returned as is (``created`` False),
        except a cancelled or failed one, which is queued again (its finished points
        stay finished, its failed ones are retried; ``points`` may then be empty).
        ``max_active``: raise QueueFull when that many jobs are queued or running
        already, when ``owner`` (whom the job belongs to) holds ``max_per_owner`` unfinished
        jobs, and when ``submitter`` (the client's address) holds ``max_per_submitter``.
        """
        now = time.time()
        with self.tx() as db:
            row = db.execute("SELECT * FROM jobs WHERE id=?", (job_id,)).fetchone()
            if row is not None and row["status"] not in ("cancelled", "failed"):
                return self._job_dict(row), False
            check_room(db, max_active, submitter, max_per_submitter, owner, max_per_owner)
            if row is not None:  # requeue a cancelled or failed job
                db.execute("UPDATE jobs SET status='queued', updated_at=?, finished_at=NULL, "
                           "error=NULL, submitter=? WHERE id=?", (now, submitter, job_id))
                db.execute("UPDATE job_points SET error=NULL, failures=0 WHERE job_id=?",
                           (job_id,))
            else:
                db.execute("INSERT INTO jobs (id, name, spec, status, n_points, created_at, "
                           "updated_at, submitter, owner, spec_hash) "
                           "VALUES (?,?,?,?,?,?,?,?,?,?)",
                           (job_id, name, json.dumps(spec), "queued", len(points), now, now,
                            submitter, owner, spec_hash))
                db.executemany("INSERT OR IGNORE INTO points (key, params, accuracy, "
                               "code_version) VALUES (?,?,?,?)",
                               [(p.key, json.dumps(p.params), accuracy, code_version)
                                for p in points])
                db.executemany("INSERT INTO job_points (job_id, idx, point_key, value) "
                               "VALUES (?,?,?,?)",
                               [(job_id, i, p.key, p.value) for i, p in enumerate(points)])
            row = db.execute("SELECT * FROM jobs WHERE id=?", (job_id,)).fetchone()
            return self._job_dict(row), True

    def job_by_spec(self, spec_hash: str) -> dict | None:
        """The job submitted with this spec hash (one index look-up), or None."""
        rows = self._q("SELECT * FROM jobs WHERE spec_hash=? LIMIT 1", (spec_hash,))
        return self._job_dict(rows[0]) if rows else None

    def meta(self, name: str, make) -> str:
        """The store's value ``name``, set to ``make()`` the first time it is asked for."""
        with self.tx() as db:
            row = db.execute("SELECT value FROM meta WHERE name=?", (name,)).fetchone()
            if row is not None:
                return row[0]
            value = make()
            db.execute("INSERT INTO meta (name, value) VALUES (?,?)", (name, value))
            return value

    @staticmethod
    def _job_dict(row) -> dict:
        d = dict(row)
        d["spec"] = json.loads(d["spec"])
        for private in ("seq", "submitter", "spec_hash"):
            d.pop(private, None)
        return d

    def statuses(self, job_ids) -> dict[str, str]:
        ids = list(set(job_ids))
        if not ids:
            return {}
        rows = self._q(f"SELECT id, status FROM jobs WHERE id IN ({','.join('?' * len(ids))})",
                       ids)
        return {r["id"]: r["status"] for r in rows}

    def job(self, job_id: str) -> dict | None:
        rows = self._q("SELECT * FROM jobs WHERE id=?", (job_id,))
        return self._job_dict(rows[0]) if rows else None

    @staticmethod
    def _where(status: str | None, owner: str | None) -> tuple[str, tuple]:
        conds, args = [], []
        for column, value in (("owner", owner), ("status", status)):
            if value is not None:
                conds.append(f"{column}=?")
                args.append(value)
        return (" WHERE " + " AND ".join(conds)) if conds else "", tuple(args)

    def jobs(self, offset: int = 0, limit: int = 50, status: str | None = None,
             owner: str | None = None) -> list[dict]:
        """Newest first; with ``owner``, that owner's jobs only (an index walk of
        ``offset + limit`` rows, whatever the table holds)."""
        where, args = self._where(status, owner)
        rows = self._q(f"SELECT * FROM jobs{where} ORDER BY seq DESC LIMIT ? OFFSET ?",
                       (*args, limit, offset))
        return [self._job_dict(r) for r in rows]

    def count_jobs(self, status: str | None = None, owner: str | None = None) -> int:
        where, args = self._where(status, owner)
        return self._q(f"SELECT COUNT(*) FROM jobs{where}", args)[0][0]

    def count_active(self) -> int:
        return self._q("SELECT COUNT(*) FROM jobs WHERE status IN ('queued','running')")[0][0]

    def active_jobs(self) -> list[dict]:
        rows = self._q("SELECT * FROM jobs WHERE status IN ('queued','running') ORDER BY seq")
        return [self._job_dict(r) for r in rows]

    def set_status(self, job_id: str, status: str, *, only_from: tuple = (),
                   error: str | None = None) -> bool:
        """Change a job's status (if it is in ``only_from``, when given); True if changed."""
        assert status in STATUSES
        now = time.time()
        with self.tx() as db:
            row = db.execute("SELECT status FROM jobs WHERE id=?", (job_id,)).fetchone()
            if row is None or (only_from and row["status"] not in only_from):
                return False
            sets = ["status=?", "updated_at=?"]
            args: list = [status, now]
            if status == "running":
                sets.append("started_at=COALESCE(started_at, ?)")
                args.append(now)
            if status in ("done", "failed", "cancelled"):
                sets.append("finished_at=?")
                args.append(now)
            if error is not None:
                sets.append("error=?")
                args.append(error)
            db.execute(f"UPDATE jobs SET {', '.join(sets)} WHERE id=?", (*args, job_id))
            if status in ENDED and self.keep_ended is not None:
                prune(db, self.keep_ended)
            return True

    def requeue_running(self) -> int:
        """After a restart: every job left 'running' is 'queued' again."""
        with self.tx() as db:
            return db.execute("UPDATE jobs SET status='queued', updated_at=? "
                              "WHERE status='running'", (time.time(),)).rowcount

    # -- points ----------------------------------------------------------------
    def job_points(self, job_id: str) -> list[dict]:
        rows = self._q(
            "SELECT jp.idx, jp.point_key, jp.value, jp.error, jp.failures, p.params, p.accuracy, p.result, "
            "p.attempts, p.computations, p.computed_at, p.executor FROM job_points jp "
            "JOIN points p ON p.key = jp.point_key WHERE jp.job_id=? ORDER BY jp.idx",
            (job_id,))
        out = []
        for r in rows:
            d = dict(r)
            d["params"] = json.loads(d["params"])
            d["result"] = json.loads(d["result"]) if d["result"] is not None else None
            out.append(d)
        return out

    def pending_points(self, job_id: str) -> list[dict]:
        """The job's points with neither a result nor an error, in order."""
        rows = self._q(
            "SELECT jp.idx, jp.point_key, p.params, p.accuracy, jp.failures FROM job_points jp "
            "JOIN points p ON p.key = jp.point_key "
            "WHERE jp.job_id=? AND p.result IS NULL AND jp.error IS NULL ORDER BY jp.idx",
            (job_id,))
        return [{**dict(r), "params": json.loads(r["params"])} for r in rows]

    def point_counts(self, job_id: str) -> dict:
        r = self._q(
            "SELECT COUNT(*) AS total, SUM(p.result IS NOT NULL) AS done, "
            "SUM(p.result IS NULL AND jp.error IS NOT NULL) AS failed FROM job_points jp "
            "JOIN points p ON p.key = jp.point_key WHERE jp.job_id=?", (job_id,))[0]
        return {"total": r["total"] or 0, "done": r["done"] or 0, "failed": r["failed"] or 0}

    def point(self, key: str) -> dict | None:
        rows = self._q("SELECT * FROM points WHERE key=?", (key,))
        if not rows:
            return None
        d = dict(rows[0])
        d["params"] = json.loads(d["params"])
        d["result"] = json.loads(d["result"]) if d["result"] is not None else None
        return d

    def mark_attempt(self, key: str) -> int:
        with self.tx() as db:
            db.execute("UPDATE points SET attempts = attempts + 1 WHERE key=?", (key,))
            return db.execute("SELECT attempts FROM points WHERE key=?", (key,)).fetchone()[0]

    def save_result(self, key: str, result: dict, executor: str) -> bool:
        """Write a point's result once; False if it had one already (never overwritten)."""
        with self.tx() as db:
            cur = db.execute("UPDATE points SET result=?, computed_at=?, executor=?, "
                             "computations = computations + 1 WHERE key=? AND result IS NULL",
                             (jsonsafe.dumps(result), time.time(), executor, key))
            return cur.rowcount == 1

    def count_failure(self, job_id: str, key: str) -> int:
        """One more failed attempt of the point in this job (its worker died); the
        job's count of them."""
        with self.tx() as db:
            db.execute("UPDATE job_points SET failures = failures + 1 WHERE job_id=? AND "
                       "point_key=?", (job_id, key))
            row = db.execute("SELECT MAX(failures) FROM job_points WHERE job_id=? AND "
                             "point_key=?", (job_id, key)).fetchone()
            return row[0] or 0

    def fail_point(self, job_id: str, key: str, error: str) -> None:
        """Record that a point of this job failed (other jobs, and this one resubmitted,
        retry it)."""
        with self.tx() as db:
            db.execute("UPDATE job_points SET error=? WHERE job_id=? AND point_key=?",
                       (error[:2000], job_id, key))
