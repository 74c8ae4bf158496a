"""The job runner: a queue of sweep jobs over a Store and an Executor.

* ``submit(spec, owner)`` writes the job and its points in one transaction; the job id
  is the hash of its point keys and owner, so the same owner submitting the same sweep
  again gets the same job (found by the spec's hash).
* One dispatcher thread keeps up to ``executor.capacity`` points in flight, oldest job
  first.  A point whose key already has a result (from any job, any run) is served
  from the store and never recomputed; a key in flight is not dispatched twice.
* ``start()`` resumes: jobs left ``running`` by a dead process are queued again and
  only their points without a result are computed.
* ``cancel(id)`` marks the job cancelled (one transaction) and stops its running
  points through the executor's cancel signal; a point that has not stopped
  ``CANCEL_GRACE_S`` later has its worker killed (and replaced), so a hung worker never
  keeps a slot.  The runner enforces ``point_timeout_s`` the same way.
* A point that raises or times out is recorded as failed *for that job*; one whose
  worker dies ``max_attempts`` times in that job likewise.  A dispatch cut short by the
  server's own stop (SIGTERM, SIGKILL) is no attempt: the point stays pending.  The job
  goes on with the rest and ends ``failed`` (its other results kept), else ``done``;
  resubmitting a failed job retries its failed points.
* A result whose save failed (a full disk) is kept and saved again; it costs no attempt.

The runner knows nothing of HTTP; :class:`crackscope.sweeps.service.JobService` (the
server's) and the CLI wrap it.
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import threading
import time

from .. import __version__
from .executors import Executor, WorkerDied
from .flights import Flight, enforce
from .spec import SweepSpec, job_id as make_job_id, point_key, point_params, spec_hash
from .store import ACTIVE, NewPoint, QueueFull, Store
from .upkeep import ErrorLog, Lease

log = logging.getLogger("crackscope.jobs")

__all__ = ["JobRunner", "QueueFull"]


class JobRunner:
    def __init__(self, store: Store, executor: Executor, *, max_queued_jobs: int | None = None,
                 max_points_per_job: int | None = None, point_timeout_s: float | None = None,
                 max_attempts: int = 3, poll_s: float = 0.1,
                 memory_budget: float | None = None, max_jobs_per_client: int | None = None,
                 max_jobs_per_address: int | None = None, lease_s: float = 30.0,
                 log_every_s: float = 60.0):
        self.store, self.executor = store, executor
        self.memory_budget = memory_budget
        self.max_jobs_per_client = max_jobs_per_client  # per owner token
        self.max_jobs_per_address = max_jobs_per_address
        self.lease = Lease(store, lease_s)
        self.max_queued_jobs = max_queued_jobs
        self.max_points_per_job = max_points_per_job
        self.point_timeout_s = point_timeout_s
        self.max_attempts = max_attempts
        self.poll_s = poll_s
        self._flights: dict[cf.Future, Flight] = {}
        self._lock = threading.RLock()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._cancelled: set[str] = set()
        self._unsaved: dict[str, dict] = {}  # key -> outcome whose save failed
        self._errors = ErrorLog(log_every_s)
        self.computed = 0  # points computed by this runner (not served from the store)

    # -- the public side (any thread) ---------------------------------------------
    def submit(self, spec: SweepSpec, owner: str | None = None,
               submitter: str | None = None) -> tuple[dict, bool]:
        """(job, created); raises SpecError for a point that cannot run, QueueFull.

        ``owner``: the hash of the submitting client's token; the same sweep from another
        owner is another job over the same shared points.  A spec submitted before is
        found by its hash, without expanding or checking its points again."""
        sh = spec_hash(spec, owner)
        known = self.store.job_by_spec(sh)
        if known is not None:
            jid, new = known["id"], []
        else:
            pts = spec.check(self.max_points_per_job, self.memory_budget)
            start = spec.point_start()
            keys = [point_key(p, spec.accuracy, start=start) for p in pts]
            new = [NewPoint(k, point_params(p, start), v)
                   for k, p, v in zip(keys, pts, spec.swept_values())]
            jid = make_job_id(keys, owner)
        job, created = self.store.create_job(jid, spec.model_dump(mode="json"), spec.name,
                                             spec.accuracy, __version__, new,
                                             max_active=self.max_queued_jobs, owner=owner,
                                             spec_hash=sh, submitter=submitter,
                                             max_per_submitter=self.max_jobs_per_address,
                                             max_per_owner=self.max_jobs_per_client)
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
                        f.stop()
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
                f.stop()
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
                self._enforce()
                self._reap()
                self._save_unsaved()
                self._stop_cancelled_elsewhere()
                if self.lease.renew():
                    self._dispatch()
                self._errors.clear()
            except Exception as exc:  # keep the queue alive; the error is in the log
                self._errors.report(exc, self.store.path)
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
                flying = {f.key for f in self._flights.values()} | set(self._unsaved)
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
                if p["failures"] >= self.max_attempts:
                    self.store.fail_point(jid, p["point_key"],
                                          f"gave up after {p['failures']} attempts: its worker "
                                          "process died each time")
                    continue
                with self._lock:
                    if jid in self._cancelled:
                        break  # cancelled while this loop ran
                self.store.mark_attempt(p["point_key"])
                task = self.executor.submit(p["params"], p["accuracy"], self.point_timeout_s)
                with self._lock:
                    self._flights[task.future] = Flight(task, jid, p["idx"], p["point_key"],
                                                         time.monotonic())
                    flying.add(p["point_key"])
                    if jid in self._cancelled:  # cancel() ran between the check and here
                        self._flights[task.future].stop()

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
                        f.stop()

    def _finish(self, jid: str) -> None:
        c = self.store.point_counts(jid)
        if c["done"] + c["failed"] < c["total"]:
            return
        if c["failed"]:
            self.store.set_status(jid, "failed", only_from=ACTIVE,
                                  error=f"{c['failed']} of {c['total']} points failed")
        else:
            self.store.set_status(jid, "done", only_from=ACTIVE)

    def _enforce(self) -> None:
        with self._lock:
            flights = list(self._flights.values())
        enforce(flights, self.point_timeout_s)

    def _reap(self) -> None:
        with self._lock:
            done = [f for f in self._flights if f.done()]
            flights = [self._flights.pop(f) for f in done]
        for fl in flights:
            fl.task.release()
            try:
                outcome = fl.task.future.result()
            except (WorkerDied, cf.process.BrokenProcessPool) as exc:
                if self._stop.is_set():
                    continue  # this server is stopping: no attempt, the point stays pending
                n = self.store.count_failure(fl.job_id, fl.key)
                log.warning("point %s of job %s: %s (attempt %d of %d)", fl.key[:12],
                            fl.job_id, exc, n, self.max_attempts)
                continue
            except BaseException as exc:  # noqa: BLE001
                log.warning("point %s of job %s failed: %r", fl.key[:12], fl.job_id, exc)
                self.store.fail_point(fl.job_id, fl.key, f"{type(exc).__name__}: {exc}")
                continue
            if outcome.get("ok"):
                self._unsaved[fl.key] = outcome
            elif outcome.get("cancelled"):
                pass  # stays pending (the job is cancelled, or another job will rerun it)
            else:
                self.store.fail_point(fl.job_id, fl.key, outcome.get("error", "failed"))

    def _save_unsaved(self) -> None:
        """Write the results computed and not yet saved (a failed save is retried here,
        the result kept in memory meanwhile: never lost, never recomputed)."""
        for key, outcome in list(self._unsaved.items()):
            if self.store.save_result(key, outcome["result"], self.executor.name):
                self.computed += 1
            del self._unsaved[key]
