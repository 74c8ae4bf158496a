"""Stored results of the reproduction's own tasks, and where those tasks run.

V–G points at an accuracy preset go through the sweep jobs (``sweeps.jobs``, the
``points`` table of the store).  Everything else the report needs (traces with
their history, tip shapes, arrest probes, inertia runs, steady-solver and static
solves) is a *task*: a JSON payload handed to a plain function of
:mod:`crackscope.reproduce.tasks`.  Its result is kept in the table
``reproduce_results`` of the same SQLite file, keyed by the SHA-256 of
(kind, payload, code version), and counted (``computations`` never exceeds 1):
re-running a reproduction serves it from there.

Tasks run on a local process pool, or on a Dask cluster (``--dask ADDRESS``).
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import json
import multiprocessing as mp
import sqlite3
import threading
import time
from pathlib import Path
from typing import Callable

from .. import __version__

SCHEMA = """
CREATE TABLE IF NOT EXISTS reproduce_results (
    key          TEXT PRIMARY KEY,
    kind         TEXT NOT NULL,
    payload      TEXT NOT NULL,
    code_version TEXT NOT NULL,
    result       TEXT NOT NULL,
    computations INTEGER NOT NULL DEFAULT 1,
    wall_s       REAL,
    computed_at  REAL
)
"""


def resolved_accuracy(payload: dict) -> dict | None:
    """The accuracy a task will run at (its preset with the payload's overrides), so that
    a task's key changes when a preset's definition does."""
    if "accuracy" not in payload:
        return None
    from dataclasses import asdict

    from .tasks import _acc

    return json.loads(json.dumps(asdict(_acc(payload)), default=str))


def task_key(kind: str, payload: dict, version: str = __version__) -> str:
    blob = json.dumps({"kind": kind, "payload": payload, "version": version,
                       "resolved_accuracy": resolved_accuracy(payload)},
                      sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()


class ResultCache:
    """The ``reproduce_results`` table (its own connection to the store's file)."""

    def __init__(self, path: str | Path):
        self._lock = threading.Lock()
        self._db = sqlite3.connect(str(path), check_same_thread=False, isolation_level=None,
                                   timeout=30.0)
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute(SCHEMA)
        self.computed = 0  # tasks computed (not served) by this process
        self.asked: set[str] = set()  # the keys of every task asked for

    def get(self, key: str):
        with self._lock:
            self.asked.add(key)
            row = self._db.execute("SELECT result FROM reproduce_results WHERE key=?",
                                   (key,)).fetchone()
        return None if row is None else json.loads(row[0])

    def put(self, key: str, kind: str, payload: dict, result, wall_s: float) -> bool:
        with self._lock:
            cur = self._db.execute(
                "INSERT OR IGNORE INTO reproduce_results (key, kind, payload, code_version, "
                "result, wall_s, computed_at) VALUES (?,?,?,?,?,?,?)",
                (key, kind, json.dumps(payload, sort_keys=True), __version__,
                 json.dumps(result), wall_s, time.time()))
            if cur.rowcount == 1:
                self.computed += 1
                return True
            self._db.execute("UPDATE reproduce_results SET computations = computations + 1 "
                             "WHERE key=?", (key,))  # would show up as a recomputation
            return False

    def counts(self) -> dict:
        with self._lock:
            rows = self._db.execute("SELECT kind, COUNT(*), MAX(computations), SUM(wall_s) "
                                    "FROM reproduce_results GROUP BY kind").fetchall()
        return {k: {"n": n, "max_computations": c, "wall_s": w} for k, n, c, w in rows}

    def close(self) -> None:
        with self._lock:
            self._db.close()


def _call(kind: str, payload: dict):
    from . import tasks

    t0 = time.perf_counter()
    out = getattr(tasks, kind)(payload)
    return out, time.perf_counter() - t0


def _init_worker() -> None:
    try:
        import numba

        numba.set_num_threads(1)  # one core per worker
    except Exception:  # pragma: no cover
        pass


class TaskPool:
    """Runs tasks (``tasks.<kind>(payload)``) on a process pool or a Dask cluster."""

    def __init__(self, workers: int = 2, dask_address: str | None = None):
        self.dask_address = dask_address
        self._client = None
        self._pool = None
        self.workers = workers
        if dask_address:
            from distributed import Client

            self._client = Client(dask_address, timeout=20, set_as_default=False)

    def _submit(self, kind: str, payload: dict):
        if self._client is not None:
            return self._client.submit(_call, kind, payload, pure=False)
        if self._pool is None:
            methods = mp.get_all_start_methods()
            ctx = mp.get_context("forkserver" if "forkserver" in methods else "spawn")
            self._pool = cf.ProcessPoolExecutor(self.workers, mp_context=ctx,
                                                initializer=_init_worker)
        return self._pool.submit(_call, kind, payload)

    def map(self, cache: ResultCache, kind: str, payloads: list[dict],
            log: Callable[[str], None] = lambda s: None) -> list:
        return self.map_items(cache, [(kind, p) for p in payloads], log)

    def map_items(self, cache: ResultCache, items: list[tuple[str, dict]],
                  log: Callable[[str], None] = lambda s: None) -> list:
        """Results for every (kind, payload): stored ones served, the rest computed in
        parallel (submitted in the order given: put the longest first)."""
        keys = [task_key(k, p) for k, p in items]
        out: list = [None] * len(items)
        todo: dict = {}
        first: dict[str, int] = {}
        for i, (key, (kind, p)) in enumerate(zip(keys, items)):
            hit = cache.get(key)
            if hit is not None:
                out[i] = hit
            elif key in first:
                continue  # the same task twice in one call: computed once
            else:
                first[key] = i
                todo[self._submit(kind, p)] = i
        if todo:
            kinds = sorted({items[i][0] for i in todo.values()})
            log(f"tasks: computing {len(todo)} of {len(items)} ({', '.join(kinds)}); "
                "the rest from the store")
        errors = []
        for fut in _as_completed(todo, self._client):
            i = todo[fut]
            try:
                res, wall = fut.result()
            except Exception as exc:  # the others go on (and are stored); raised below
                errors.append((items[i][0], exc))
                log(f"  {items[i][0]} FAILED: {type(exc).__name__}: {str(exc).splitlines()[0]}")
                continue
            cache.put(keys[i], items[i][0], items[i][1], res, wall)
            out[i] = res
            log(f"  {items[i][0]} done in {wall:.1f} s")
        if errors:
            kind, exc = errors[0]
            raise RuntimeError(f"{len(errors)} task(s) failed; first: {kind}: {exc}") from exc
        for i, k in enumerate(keys):
            if out[i] is None:
                out[i] = out[first[k]]
        return out

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        if self._client is not None:
            self._client.close()
            self._client = None


def _as_completed(futs, client):
    if client is not None:
        from distributed import as_completed

        return as_completed(list(futs), loop=client.loop)
    return cf.as_completed(list(futs))
