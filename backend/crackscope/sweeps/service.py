"""JobService: the store, the executor and the runner of one server process.

The app builds one from its ``Settings`` and awaits ``start()``/``stop()`` in its
lifespan; the ``/api/jobs`` routes reach it through a FastAPI dependency.
"""

from __future__ import annotations

import asyncio
import logging
import secrets
import sqlite3

from ..settings import Settings
from .executors import make_executor
from .jobs import JobRunner
from .store import Store

log = logging.getLogger("crackscope.api.jobs")


class JobService:
    """Sweep jobs of one server: ``runner`` is None until started (or when the
    executor could not be reached: ``error`` says why)."""

    def __init__(self, settings: Settings):
        self.settings = settings
        self.db_path = str(settings.db_path)
        self.dask_address = settings.dask_address or None
        self.max_points_per_job = settings.max_points_per_job
        self.max_queued_jobs = settings.max_queued_jobs
        self.workers = settings.workers
        self.point_timeout_s = settings.point_timeout_s
        self.store: Store | None = None
        self.runner: JobRunner | None = None
        self.executor = None
        self.error: str | None = None
        self.token_key: bytes | None = None  # the key of client tokens, kept in the store

    async def start(self) -> None:
        # the explorer still serves when any of this fails; /api/jobs answers 503 with why
        try:
            self.store = await asyncio.to_thread(Store, self.db_path,
                                                 self.settings.job_history)
        except (sqlite3.Error, OSError) as exc:
            self.error = f"the database {self.db_path} is unusable: {exc}"
            log.error("sweep jobs disabled: %s", self.error)
            return
        try:
            self.executor = await asyncio.to_thread(make_executor, self.dask_address,
                                                    self.workers)
        except Exception as exc:
            self.error = f"cannot reach the Dask scheduler at {self.dask_address}: {exc}"
            log.error("sweep jobs disabled: %s", self.error)
            self.store.close()
            self.store = None
            return
        try:
            self.token_key = bytes.fromhex(await asyncio.to_thread(
                self.store.meta, "token_key", lambda: secrets.token_hex(32)))
        except sqlite3.Error as exc:  # a full disk: tokens last as long as this process
            log.error("the database %s holds no token key (%s): owner tokens of this "
                      "server end with it", self.db_path, exc)
        s = self.settings
        self.runner = JobRunner(self.store, self.executor, max_queued_jobs=self.max_queued_jobs,
                                max_points_per_job=self.max_points_per_job,
                                point_timeout_s=self.point_timeout_s,
                                memory_budget=s.run_memory_budget(),
                                max_jobs_per_client=s.max_jobs_per_client,
                                max_jobs_per_address=s.max_jobs_per_address, lease_s=s.lease_s)
        self.runner.start()
        log.info("sweep jobs: store %s, executor %s", self.db_path, self.executor.describe())

    async def stop(self) -> None:
        if self.runner is not None:
            await asyncio.to_thread(self.runner.stop)
        if self.executor is not None:
            await asyncio.to_thread(self.executor.close)
        if self.store is not None:
            self.store.close()
        self.runner = self.executor = self.store = None

    def read_only_reason(self) -> str | None:
        """Why this server may not change the jobs (another server holds the lease of its
        database: it runs them, and only it submits and cancels), or None."""
        lease = self.runner.lease if self.runner is not None else None
        if lease is None or lease.held or lease.holder is None or lease.same_process:
            return None
        return (f"this server stands by, read-only: the sweep jobs of {self.db_path} are run "
                f"by another server ({lease.holder_id}); submit and cancel there. This one "
                f"takes over if that server stops renewing its lease for "
                f"{self.settings.lease_s:g} s (CRACKSCOPE_LEASE_S)")

    def describe(self) -> dict:
        lease = self.runner.lease if self.runner is not None else None
        return {"db_path": self.db_path, "executor": self.executor.describe() if self.executor
                else None, "max_points_per_job": self.max_points_per_job,
                "max_queued_jobs": self.max_queued_jobs,
                "runs_jobs": bool(lease and lease.held),
                "jobs_run_by": lease.holder_id if lease else None}
