"""The reproduction's context: the store, the sweep-job runner, the task pool.

* V–G points (RunParams at an accuracy preset) are submitted as sweep jobs
  (``SweepSpec`` over ``eps0``) to a :class:`~crackscope.sweeps.jobs.JobRunner`
  on a local pool or Dask; the store serves a point it has already computed.
* Other computations are tasks (:mod:`.tasks`), stored in ``reproduce_results``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ..params import RunParams
from ..sweeps.executors import make_executor
from ..sweeps.jobs import JobRunner
from ..sweeps.spec import SweepSpec
from ..sweeps.store import Store
from .cache import ResultCache, TaskPool
from .plan import Plan, eps0_for


class Context:
    def __init__(self, plan: Plan, store_path: Path, *, dask: str | None = None,
                 workers: int | None = None, quiet: bool = False,
                 started: float | None = None):
        self.plan = plan
        self.quiet = quiet
        self.workers = workers or plan.workers
        self.dask = dask
        self.store = Store(store_path)
        self.cache = ResultCache(store_path)
        self._executor = make_executor(dask, self.workers)
        self.runner = JobRunner(self.store, self._executor)
        self.runner.start()
        self.pool = TaskPool(self.workers, dask)
        self.jobs: dict[str, str] = {}     # label -> job id
        self.t0 = time.monotonic() if started is None else started  # the log's clock
        self.computed_points = 0
        self.total_points = 0

    def log(self, msg: str) -> None:
        if not self.quiet:
            print(f"[{time.monotonic() - self.t0:7.1f} s] {msg}", file=sys.stderr, flush=True)

    # -- V–G jobs ------------------------------------------------------------------
    def submit_vg(self, label: str, base: RunParams, G: list[float],
                  accuracy: str = "standard") -> str:
        eps = [eps0_for(g, base.eps_c) for g in G]
        spec = SweepSpec(name=f"reproduce:{label}", base=base.model_dump(), param="eps0",
                         values=eps, accuracy=accuracy)
        job, created = self.runner.submit(spec)
        self.jobs[label] = job["id"]
        return job["id"]

    def wait_jobs(self) -> None:
        for label, jid in self.jobs.items():
            job = self.runner.wait(jid)
            if job["status"] != "done":
                self.log(f"job {label}: {job['status']} ({job.get('error')})")
        self.computed_points = self.runner.computed
        self.total_points = len({p["point_key"] for j in set(self.jobs.values())
                                 for p in self.store.job_points(j)})
        self.log(f"V-G jobs done: {self.computed_points} of {self.total_points} points "
                 "computed, the rest from the store")

    def vg(self, label: str) -> list[dict]:
        """The results of a V–G job (each the RunResult dict, or None if it failed)."""
        jid = self.jobs[label]
        if self.runner is not None:
            self.runner.wait(jid)
        return [p["result"] for p in self.store.job_points(jid)]

    def close_jobs(self) -> None:
        """Stop the job runner and its workers (frees the cores for the tasks)."""
        if self.runner is not None:
            self.runner.stop()
            self._executor.close()
            self.runner = None

    # -- tasks ----------------------------------------------------------------------
    def tasks(self, items: list[tuple[str, dict]]) -> list:
        """Compute many tasks at once, in parallel; their results in order."""
        return self.pool.map_items(self.cache, items, self.log)

    def task(self, kind: str, payload: dict):
        return self.pool.map(self.cache, kind, [payload])[0]

    def close(self) -> None:
        self.close_jobs()
        self.pool.close()
        self.cache.close()
        self.store.close()
