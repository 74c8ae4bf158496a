"""The SQLite store of sweep jobs and computed points (stdlib sqlite3, WAL mode).

Three tables:

``points``
    one row per distinct point (key = SHA-256 of parameters, accuracy, code version):
    the result JSON once computed, ``attempts`` (dispatches), ``computations`` (results
    written: never more than 1) and ``computed_at``. This is the cache that serves an
    identical point without recomputing it, across jobs and restarts.
``jobs``
    one row per job (id = hash of its point keys): spec, status, timestamps.
``job_points``
    the job's ordered points (job id, index, point key) and a per-job error for a
    point that failed.
``job_clients``
    which clients (browsers, by their client id) submitted the job: they may cancel it.

Every change is one transaction (``BEGIN IMMEDIATE`` ... ``COMMIT``): a job is
written with all its points or not at all, and a result is written at most once
(``UPDATE ... WHERE result IS NULL``).  One connection per store, guarded by a lock,
so the store can be shared by the API's event loop and the runner thread.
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

STATUSES = ("queued", "running", "done", "failed", "cancelled")
ACTIVE = ("queued", "running")

SCHEMA = """
CREATE TABLE IF NOT EXISTS points (
    key           TEXT PRIMARY KEY,
    params        TEXT NOT NULL,
    accuracy      TEXT NOT NULL,
    code_version  TEXT NOT NULL,
    result        TEXT,
    attempts      INTEGER NOT NULL DEFAULT 0,
    computations  INTEGER NOT NULL DEFAULT 0,
    computed_at   REAL,
    executor      TEXT
);
CREATE TABLE IF NOT EXISTS jobs (
    seq          INTEGER PRIMARY KEY AUTOINCREMENT,
    id           TEXT NOT NULL UNIQUE,
    name         TEXT,
    spec         TEXT NOT NULL,
    status       TEXT NOT NULL CHECK (status IN ('queued','running','done','failed','cancelled')),
    n_points     INTEGER NOT NULL,
    created_at   REAL NOT NULL,
    updated_at   REAL NOT NULL,
    started_at   REAL,
    finished_at  REAL,
    error        TEXT
);
CREATE TABLE IF NOT EXISTS job_points (
    job_id     TEXT NOT NULL REFERENCES jobs(id),
    idx        INTEGER NOT NULL,
    point_key  TEXT NOT NULL REFERENCES points(key),
    value      REAL NOT NULL,
    error      TEXT,
    PRIMARY KEY (job_id, idx)
);
CREATE TABLE IF NOT EXISTS job_clients (
    job_id     TEXT NOT NULL REFERENCES jobs(id),
    client     TEXT NOT NULL,
    PRIMARY KEY (job_id, client)
);
CREATE INDEX IF NOT EXISTS job_points_key ON job_points(point_key);
CREATE INDEX IF NOT EXISTS jobs_status ON jobs(status);
CREATE TABLE IF NOT EXISTS lease (
    id       INTEGER PRIMARY KEY CHECK (id = 1),
    owner    TEXT NOT NULL,
    expires  REAL NOT NULL
);
"""
#: Columns added after the first release: (table, column, declaration).
MIGRATIONS = (("jobs", "submitter", "TEXT"),)


@dataclass
class NewPoint:
    key: str
    params: dict
    value: float


class Store:
    def __init__(self, path: str | Path):
        self.path = Path(path)
        if str(path) != ":memory:":
            self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = threading.RLock()
        self._db = sqlite3.connect(str(path), check_same_thread=False, isolation_level=None,
                                   timeout=30.0)
        self._db.row_factory = sqlite3.Row
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=NORMAL")
        self._db.execute("PRAGMA foreign_keys=ON")
        with self.tx() as db:
            for stmt in SCHEMA.split(";"):
                if stmt.strip():
                    db.execute(stmt)
            for table, column, decl in MIGRATIONS:
                have = {r["name"] for r in db.execute(f"PRAGMA table_info({table})")}
                if column not in have:
                    db.execute(f"ALTER TABLE {table} ADD COLUMN {column} {decl}")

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
                   max_active: int | None = None, client: str | None = None,
                   submitter: str | None = None,
                   max_per_submitter: int | None = None) -> tuple[dict, bool]:
        """Insert a job and its points in one transaction; (job, created).

        An identical job that exists already is returned as is (``created`` False),
        except a cancelled or failed one, which is queued again (its finished points
        stay finished).  ``max_active``: raise QueueFull when that many jobs are
        queued or running already, and when ``submitter`` (the key the per-client limit
        counts by) holds ``max_per_submitter`` unfinished jobs.  ``client`` joins the job's
        submitters.
        """
        now = time.time()
        with self.tx() as db:
            row = db.execute("SELECT * FROM jobs WHERE id=?", (job_id,)).fetchone()
            if row is not None and row["status"] not in ("cancelled", "failed"):
                self._own(db, job_id, client)
                return self._job_dict(row), False
            if max_active is not None:
                (active,) = db.execute(
                    "SELECT COUNT(*) FROM jobs WHERE status IN ('queued','running')").fetchone()
                if active >= max_active:
                    raise QueueFull(active, max_active)
            if max_per_submitter is not None and submitter is not None:
                (mine,) = db.execute(
                    "SELECT COUNT(*) FROM jobs WHERE status IN ('queued','running') "
                    "AND submitter=?", (submitter,)).fetchone()
                if mine >= max_per_submitter:
                    raise QueueFull(mine, max_per_submitter, submitter)
            if row is not None:  # requeue a cancelled or failed job
                db.execute("UPDATE jobs SET status='queued', updated_at=?, finished_at=NULL, "
                           "error=NULL, submitter=? WHERE id=?", (now, submitter, job_id))
                db.execute("UPDATE job_points SET error=NULL WHERE job_id=?", (job_id,))
            else:
                db.execute("INSERT INTO jobs (id, name, spec, status, n_points, created_at, "
                           "updated_at, submitter) VALUES (?,?,?,?,?,?,?,?)",
                           (job_id, name, json.dumps(spec), "queued", len(points), now, now,
                            submitter))
                for p in points:
                    db.execute("INSERT OR IGNORE INTO points (key, params, accuracy, "
                               "code_version) VALUES (?,?,?,?)",
                               (p.key, json.dumps(p.params), accuracy, code_version))
                db.executemany("INSERT INTO job_points (job_id, idx, point_key, value) "
                               "VALUES (?,?,?,?)",
                               [(job_id, i, p.key, p.value) for i, p in enumerate(points)])
            self._own(db, job_id, client)
            row = db.execute("SELECT * FROM jobs WHERE id=?", (job_id,)).fetchone()
            return self._job_dict(row), True

    @staticmethod
    def _own(db, job_id: str, client: str | None) -> None:
        if client is not None:
            db.execute("INSERT OR IGNORE INTO job_clients (job_id, client) VALUES (?,?)",
                       (job_id, client))

    def owners(self, job_id: str) -> set[str]:
        """Client ids that submitted the job (empty: submitted without one)."""
        return {r[0] for r in self._q("SELECT client FROM job_clients WHERE job_id=?", (job_id,))}

    @staticmethod
    def _job_dict(row) -> dict:
        d = dict(row)
        d["spec"] = json.loads(d["spec"])
        d.pop("seq", None)
        d.pop("submitter", None)
        return d

    # -- the lease: which of the servers on this database runs the jobs ----------
    def hold_lease(self, owner: str, ttl_s: float) -> tuple[bool, str]:
        """Take or renew the lease for ``ttl_s`` seconds; (held, current holder)."""
        now = time.time()
        with self.tx() as db:
            row = db.execute("SELECT owner, expires FROM lease WHERE id=1").fetchone()
            if row is not None and row["owner"] != owner and row["expires"] > now:
                return False, row["owner"]
            db.execute("INSERT INTO lease (id, owner, expires) VALUES (1, ?, ?) "
                       "ON CONFLICT(id) DO UPDATE SET owner=excluded.owner, "
                       "expires=excluded.expires", (owner, now + ttl_s))
            return True, owner

    def release_lease(self, owner: str) -> None:
        with self.tx() as db:
            db.execute("DELETE FROM lease WHERE id=1 AND owner=?", (owner,))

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

    def jobs(self, offset: int = 0, limit: int = 50, status: str | None = None) -> list[dict]:
        if status is None:
            rows = self._q("SELECT * FROM jobs ORDER BY seq DESC LIMIT ? OFFSET ?",
                           (limit, offset))
        else:
            rows = self._q("SELECT * FROM jobs WHERE status=? ORDER BY seq DESC LIMIT ? OFFSET ?",
                           (status, limit, offset))
        return [self._job_dict(r) for r in rows]

    def count_jobs(self, status: str | None = None) -> int:
        if status is None:
            return self._q("SELECT COUNT(*) FROM jobs")[0][0]
        return self._q("SELECT COUNT(*) FROM jobs WHERE status=?", (status,))[0][0]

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
            return True

    def requeue_running(self) -> int:
        """After a restart: every job left 'running' is 'queued' again."""
        with self.tx() as db:
            return db.execute("UPDATE jobs SET status='queued', updated_at=? "
                              "WHERE status='running'", (time.time(),)).rowcount

    # -- points ----------------------------------------------------------------
    def job_points(self, job_id: str) -> list[dict]:
        rows = self._q(
            "SELECT jp.idx, jp.point_key, jp.value, jp.error, p.params, p.accuracy, p.result, "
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
            "SELECT jp.idx, jp.point_key, p.params, p.accuracy, p.attempts FROM job_points jp "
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

    def fail_point(self, job_id: str, key: str, error: str) -> None:
        """Record that a point of this job failed (other jobs may retry it)."""
        with self.tx() as db:
            db.execute("UPDATE job_points SET error=? WHERE job_id=? AND point_key=?",
                       (error[:2000], job_id, key))


class QueueFull(Exception):
    def __init__(self, active: int, limit: int, client: str | None = None):
        if client is None:
            msg = (f"{active} jobs are queued or running; the limit is {limit} "
                   "(CRACKSCOPE_MAX_QUEUED_JOBS)")
        else:
            msg = (f"client {client[:64]!r} has {active} unfinished jobs; the limit per client "
                   f"is {limit} (CRACKSCOPE_MAX_JOBS_PER_CLIENT)")
        super().__init__(msg)
        self.active, self.limit, self.client = active, limit, client
