"""The tables of the job store and the migrations that bring an older store up to date.

``PRAGMA user_version`` holds the schema version of a store; :func:`migrate` runs every
step above it in the store's opening transaction, so a store written by any earlier
release opens (its jobs and points kept).

Version 2 (this one):
* ``jobs.owner``: the SHA-256 of the secret token of the client that submitted the job
  (only it may cancel the job; a second client submitting the same sweep gets its own
  job over the same shared points); ``jobs.spec_hash``: the hash of (spec, owner, code
  version), which finds an existing job in one index look-up;
* ``job_points.failures``: the failed attempts of that point *for that job* (a give-up
  belongs to the job, never to the shared ``points`` row);
* indexes for a client's own list, the status filter and the retention of ended jobs;
* ``meta``: the store's own values (the key that signs client tokens).
"""

from __future__ import annotations

import sqlite3

VERSION = 2

BASE = """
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
COLUMNS = (("jobs", "submitter", "TEXT"), ("jobs", "owner", "TEXT"),
           ("jobs", "spec_hash", "TEXT"),
           ("job_points", "failures", "INTEGER NOT NULL DEFAULT 0"))

V2 = """
CREATE INDEX IF NOT EXISTS jobs_owner_seq ON jobs(owner, seq);
CREATE INDEX IF NOT EXISTS jobs_status_seq ON jobs(status, seq);
CREATE INDEX IF NOT EXISTS jobs_finished ON jobs(finished_at) WHERE finished_at IS NOT NULL;
CREATE INDEX IF NOT EXISTS jobs_spec_hash ON jobs(spec_hash);
CREATE TABLE IF NOT EXISTS meta (
    name   TEXT PRIMARY KEY,
    value  TEXT NOT NULL
);
"""


def _script(db: sqlite3.Connection, text: str) -> None:
    for stmt in text.split(";"):
        if stmt.strip():
            db.execute(stmt)


def migrate(db: sqlite3.Connection) -> int:
    """Bring the store to :data:`VERSION` inside the caller's transaction; the version it
    had.  Every step is idempotent, so an interrupted or concurrent opening is harmless."""
    (had,) = db.execute("PRAGMA user_version").fetchone()
    if had >= VERSION:
        return had
    _script(db, BASE)
    for table, column, decl in COLUMNS:
        have = {r[1] for r in db.execute(f"PRAGMA table_info({table})")}
        if column not in have:
            db.execute(f"ALTER TABLE {table} ADD COLUMN {column} {decl}")
    _script(db, V2)
    db.execute(f"PRAGMA user_version = {VERSION}")
    return had
