"""The job runner: a queue of sweep jobs over a Store and an Executor.

* ``submit(spec)`` writes the job and its points in one transaction; the job id is the
  hash of its point keys, so submitting the same sweep again returns the same job.
* One dispatcher thread keeps up to ``executor.capacity`` points in flight, oldest job
  first.  A point whose key already has a result (from any job, any run) is served
  from the store and never recomputed; a key in flight is not dispatched twice.
* ``start()`` resumes: jobs left ``running`` by a dead process are queued again and
  only their points without a result are computed.
* ``cancel(id)`` marks the job cancelled (one transaction) and stops its running
  points through the executor's cancel signal.
* A point that raises, times out (``point_timeout_s``) or kills its worker
  ``max_attempts`` times is recorded as failed for that job; the job goes on with the
  rest and ends ``failed`` (its other results kept), else ``done``.

The runner knows nothing of HTTP; :class:`crackscope.sweeps.service.JobService` (the
server's) and the CLI wrap it.
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import math
import os
import socket
import threading
import time
import uuid
from dataclasses import dataclass

from .. import __version__
from .executors import Executor
from .spec import SweepSpec, job_id as make_job_id, point_key, point_params
from .store import ACTIVE, NewPoint, QueueFull, Store

log = logging.getLogger("crackscope.jobs")

__all__ = ["JobRunner", "QueueFull"]


@dataclass
class _Flight:
    task: object
    job_id: str
    idx: int
    key: str
    started: float


class JobRunner:
    def __init__(self, store: Store, executor: Executor, *, max_queued_jobs: int | None = None,
                 max_points_per_job: int | None = None, point_timeout_s: float | None = None,
                 max_attempts: int = 3, poll_s: float = 0.1,
                 memory_budget: float | None = None, max_jobs_per_client: int | None = None,
                 lease_s: float = 30.0):
        self.store, self.executor = store, executor
        self.memory_budget = memory_budget
        self.max_jobs_per_client = max_jobs_per_client
        self.lease = Lease(store, lease_s)
        self.max_queued_jobs = max_queued_jobs
        self.max_points_per_job = max_points_per_job
        self.point_timeout_s = point_timeout_s
        self.max_attempts = max_attempts
        self.poll_s = poll_s
        self._flights: dict[cf.Future, _Flight] = {}
        self._lock = threading.RLock()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._cancelled: set[str] = set()
        self.computed = 0  # points computed by this runner (not served from the store)

    # -- the public side (any thread) ---------------------------------------------
    def submit(self, spec: SweepSpec, client: str | None = None,
               submitter: str | None = None) -> tuple[dict, bool]:
        """(job, created); raises SpecError for a point that cannot run, QueueFull."""
        pts = spec.check(self.max_points_per_job, self.memory_budget)
        values = spec.swept_values()
        start = spec.point_start()
        keys = [point_key(p, spec.accuracy, start=start) for p in pts]
        new = [NewPoint(k, point_params(p, start), v) for k, p, v in zip(keys, pts, values)]
        jid = make_job_id(keys)
        job, created = self.store.create_job(jid, spec.model_dump(mode="json"), spec.name,
                                             spec.accuracy, __version__, new,
                                             max_active=self.max_queued_jobs, client=client,
                                             submitter=submitter,
                                             max_per_submitter=self.max_jobs_per_client)
        with self._lock:
            self._cancelled.discard(jid)
        self._wake.set()
        return job, created

    def cancel(self, job_id: str) -> bool:
        """Cancel a queued or running job; True if it was active."""
        with self._lock:
            self._cancelled.add(job_id)  # first: the dispatcher starts nothing more for it
        changed = self.store.set_status(job_id, "cancelled", only_from=ACTIVE)
        if changed:
            with self._lock:
                for f in self._flights.values():
                    if f.job_id == job_id and not self._needed_elsewhere(f.key, job_id):
                        f.task.cancel()
            self._wake.set()
        return changed

    def running_points(self, job_id: str) -> dict[int, float | None]:
        """idx -> progress fraction of the job's points now in flight."""
        with self._lock:
            out = {}
            for f in self._flights.values():
                if f.job_id == job_id:
                    try:
                        out[f.idx] = f.task.progress()
                    except Exception:
                        out[f.idx] = None
            return out

    def in_flight(self) -> int:
        with self._lock:
            return len(self._flights)

    def start(self) -> None:
        if self.lease.renew(force=True):
            n = self.store.requeue_running()
            if n:
                log.info("resuming %d unfinished job(s)", n)
        self._stop.clear()
        self._thread = threading.Thread(target=self._loop, name="crackscope-jobs", daemon=True)
        self._thread.start()

    def stop(self, timeout: float = 15.0) -> None:
        self._stop.set()
        self._wake.set()
        with self._lock:
            for f in self._flights.values():
                f.task.cancel()
        if self._thread is not None:
            self._thread.join(timeout)
            self._thread = None
        self.lease.release()

    def wait(self, job_id: str, timeout: float | None = None,
             on_progress=None) -> dict:
        """Block until the job is no longer active (CLI); the job dict."""
        t0 = time.monotonic()
        while True:
            job = self.store.job(job_id)
            if on_progress is not None:
                on_progress(self, job)
            if job is None or job["status"] not in ACTIVE:
                return job
            if timeout is not None and time.monotonic() - t0 > timeout:
                return job
            time.sleep(0.1)

    # -- the dispatcher thread --------------------------------------------------------
    def _needed_elsewhere(self, key: str, job_id: str) -> bool:
        for j in self.store.active_jobs():
            if j["id"] != job_id and any(p["point_key"] == key
                                         for p in self.store.pending_points(j["id"])):
                return True
        return False

    def _loop(self) -> None:
        while not self._stop.is_set():
            try:
                self._reap()
                self._stop_cancelled_elsewhere()
                if self.lease.renew():
                    self._dispatch()
            except Exception:  # keep the queue alive; the error is in the log
                log.exception("job runner error")
                time.sleep(0.5)
            with self._lock:
                futs = list(self._flights)
            if futs:
                cf.wait(futs, timeout=self.poll_s, return_when=cf.FIRST_COMPLETED)
            else:
                self._wake.wait(self.poll_s * 5)
            self._wake.clear()
        # stopping: wait briefly for cancelled points to come back, leave the rest pending
        with self._lock:
            futs = list(self._flights)
        cf.wait(futs, timeout=5.0)

    def _dispatch(self) -> None:
        for job in self.store.active_jobs():
            if self._stop.is_set():
                return
            jid = job["id"]
            pending = self.store.pending_points(jid)
            with self._lock:
                flying = {f.key for f in self._flights.values()}
                mine = any(f.job_id == jid for f in self._flights.values())
            if not pending:
                if not mine:
                    self._finish(jid)
                continue
            if job["status"] == "queued":
                self.store.set_status(jid, "running", only_from=("queued",))
            for p in pending:
                if p["point_key"] in flying:
                    continue  # in flight for this or another job
                with self._lock:
                    if len(self._flights) >= self.executor.capacity:
                        return
                if p["attempts"] >= self.max_attempts:
                    self.store.fail_point(jid, p["point_key"],
                                          f"gave up after {p['attempts']} attempts")
                    continue
                with self._lock:
                    if jid in self._cancelled:
                        break  # cancelled while this loop ran
                self.store.mark_attempt(p["point_key"])
                task = self.executor.submit(p["params"], p["accuracy"], self.point_timeout_s)
                with self._lock:
                    self._flights[task.future] = _Flight(task, jid, p["idx"], p["point_key"],
                                                         time.monotonic())
                    flying.add(p["point_key"])
                    if jid in self._cancelled:  # cancel() ran between the check and here
                        task.cancel()

    def _stop_cancelled_elsewhere(self) -> None:
        """Cancel the flights of jobs that are no longer active in the store (a cancel
        through another server on the same database)."""
        with self._lock:
            jobs = {f.job_id for f in self._flights.values()}
        gone = {j for j, st in self.store.statuses(jobs).items() if st not in ACTIVE}
        if gone:
            with self._lock:
                self._cancelled |= gone
                for f in self._flights.values():
                    if f.job_id in gone and not self._needed_elsewhere(f.key, f.job_id):
                        f.task.cancel()

    def _finish(self, jid: str) -> None:
        c = self.store.point_counts(jid)
        if c["done"] + c["failed"] < c["total"]:
            return
        if c["failed"]:
            self.store.set_status(jid, "failed", only_from=ACTIVE,
                                  error=f"{c['failed']} of {c['total']} points failed")
        else:
            self.store.set_status(jid, "done", only_from=ACTIVE)

    def _reap(self) -> None:
        with self._lock:
            done = [f for f in self._flights if f.done()]
            flights = [self._flights.pop(f) for f in done]
        for fl in flights:
            fl.task.release()
            try:
                outcome = fl.task.future.result()
            except BaseException as exc:  # noqa: BLE001
                reset = getattr(self.executor, "reset_if_broken", None)
                if reset is not None:
                    reset(exc)
                if isinstance(exc, cf.process.BrokenProcessPool):
                    log.warning("worker died on point %s; it will be retried", fl.key[:12])
                    continue  # stays pending; attempts bound the retries
                log.warning("point %s of job %s failed: %r", fl.key[:12], fl.job_id, exc)
                self.store.fail_point(fl.job_id, fl.key, f"{type(exc).__name__}: {exc}")
                continue
            if outcome.get("ok"):
                if self.store.save_result(fl.key, outcome["result"], self.executor.name):
                    self.computed += 1
            elif outcome.get("cancelled"):
                pass  # stays pending (the job is cancelled, or another job will rerun it)
            else:
                self.store.fail_point(fl.job_id, fl.key, outcome.get("error", "failed"))


class Lease:
    """The store's lease, held by the one runner that dispatches points; a runner that
    does not hold it stands by, read-only (its server refuses submissions and cancels,
    ``JobService.read_only_reason``), and takes over once the holder stops renewing it."""

    def __init__(self, store: Store, ttl_s: float):
        self.store, self.ttl_s = store, ttl_s
        self.owner = f"{socket.gethostname()}:{os.getpid()}:{uuid.uuid4().hex[:8]}"
        self.holder: str | None = None
        self._renewed = -math.inf

    @property
    def held(self) -> bool:
        return self.holder == self.owner

    @property
    def same_process(self) -> bool:
        """The holder is another runner of this very process (an app started twice on one
        store, as test harnesses do): one server, not two."""
        return (self.holder is not None
                and self.holder.rsplit(":", 1)[0] == self.owner.rsplit(":", 1)[0])

    def renew(self, force: bool = False) -> bool:
        """Take or renew the lease (at most every ttl/3 s); True while this runner holds it."""
        now = time.monotonic()
        if force or now - self._renewed >= self.ttl_s / 3:
            self._renewed = now
            was = self.holder
            _, self.holder = self.store.hold_lease(self.owner, self.ttl_s)
            if self.holder != was:
                if self.held:
                    log.info("this server runs the jobs of %s", self.store.path)
                else:
                    log.warning("the jobs of %s are run by another server (%s); this one "
                                "stands by", self.store.path, self.holder)
        return self.held

    def release(self) -> None:
        if self.held:
            self.store.release_lease(self.owner)
            self.holder = None
