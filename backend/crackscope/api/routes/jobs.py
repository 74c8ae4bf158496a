"""/api/jobs: sweep jobs (submit, list, watch, cancel, CSV) and the JobService behind them.

The app's lifespan builds ``JobService(settings)`` and awaits ``start()``/``stop()``;
the routes reach it as ``request.app.state.jobs``.
"""

from __future__ import annotations

import asyncio
import logging
from typing import Annotated, Literal

from fastapi import APIRouter, HTTPException, Path, Query, Request, Response
from fastapi.responses import JSONResponse, PlainTextResponse

from ...sweeps.executors import make_executor
from ...sweeps.jobs import JobRunner, job_view, results_csv, setting
from ...sweeps.spec import SpecError, SweepSpec
from ...sweeps.store import STATUSES, QueueFull, Store
from ..client import client_id

log = logging.getLogger("crackscope.api.jobs")

#: Defaults of the job settings (CRACKSCOPE_<NAME> environment variables; see docs/jobs.md).
DEFAULTS = {"max_points_per_job": 200, "max_queued_jobs": 32, "workers": 0,
            "point_timeout_s": 3600.0}


class JobService:
    """The store, the executor and the runner of one server process."""

    def __init__(self, settings=None):
        if settings is None:
            from ..settings import get_settings

            settings = get_settings()
        self.settings = settings
        self.db_path = setting(settings, "db_path", ".crackscope/crackscope.db", str)
        self.dask_address = setting(settings, "dask_address", None, str) or None
        self.max_points_per_job = setting(settings, "max_points_per_job",
                                          DEFAULTS["max_points_per_job"], int)
        self.max_queued_jobs = setting(settings, "max_queued_jobs",
                                       DEFAULTS["max_queued_jobs"], int)
        self.workers = setting(settings, "workers", DEFAULTS["workers"], int) or None
        self.point_timeout_s = setting(settings, "point_timeout_s",
                                       DEFAULTS["point_timeout_s"], float)
        self.store: Store | None = None
        self.runner: JobRunner | None = None
        self.executor = None
        self.error: str | None = None

    async def start(self) -> None:
        try:
            self.executor = await asyncio.to_thread(make_executor, self.dask_address,
                                                    self.workers)
        except Exception as exc:  # the explorer still serves; /api/jobs answers 503
            self.error = f"cannot reach the Dask scheduler at {self.dask_address}: {exc}"
            log.error("sweep jobs disabled: %s", self.error)
            return
        self.store = Store(self.db_path)
        self.runner = JobRunner(self.store, self.executor, max_queued_jobs=self.max_queued_jobs,
                                max_points_per_job=self.max_points_per_job,
                                point_timeout_s=self.point_timeout_s)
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

    def describe(self) -> dict:
        return {"db_path": self.db_path, "executor": self.executor.describe() if self.executor
                else None, "max_points_per_job": self.max_points_per_job,
                "max_queued_jobs": self.max_queued_jobs}


router = APIRouter(prefix="/api/jobs", tags=["jobs"])

JobId = Annotated[str, Path(min_length=1, max_length=64, description="job id")]
ERR = {"content": {"application/json": {}}}


def _service(request: Request) -> JobService:
    svc = getattr(request.app.state, "jobs", None)
    if svc is None or svc.runner is None:
        why = getattr(svc, "error", None)
        raise HTTPException(503, "sweep jobs are not running on this server"
                                 + (f": {why}" if why else ""))
    return svc


def _job_or_404(svc: JobService, job_id: str) -> dict:
    job = svc.store.job(job_id)
    if job is None:
        raise HTTPException(404, f"no job {job_id!r}")
    return job


def _view(svc: JobService, job: dict, request: Request, *, points: bool = True) -> dict:
    """A job's view, with ``mine``: did this client submit it (and so may cancel it)."""
    owners = svc.store.owners(job["id"])
    me = client_id(request)
    return {**job_view(svc.store, svc.runner, job, points=points),
            "mine": me is not None and me in owners, "owned": bool(owners)}


@router.post("", status_code=201, summary="Submit a sweep (idempotent: the same sweep is the same job)",
             responses={200: {"description": "an identical job exists: that job"},
                        201: {"description": "the new job"},
                        422: {"description": "a bad spec; `detail[].loc` names the field"},
                        429: {"description": "the queue is full"},
                        503: {"description": "jobs are not running"}})
def submit_job(spec: SweepSpec, request: Request, response: Response) -> dict:
    svc = _service(request)
    try:
        job, created = svc.runner.submit(spec, client=client_id(request))
    except SpecError as exc:
        return JSONResponse({"detail": [exc.as_detail()]}, status_code=422)
    except QueueFull as exc:
        return JSONResponse({"detail": str(exc)}, status_code=429,
                            headers={"Retry-After": "10"})
    response.status_code = 201 if created else 200
    response.headers["Location"] = f"/api/jobs/{job['id']}"
    return _view(svc, job, request)


@router.get("", summary="Jobs, newest first (paged)")
def list_jobs(request: Request,
              offset: Annotated[int, Query(ge=0, le=1_000_000_000)] = 0,
              limit: Annotated[int, Query(ge=1, le=200)] = 20,
              status: Annotated[Literal[STATUSES] | None, Query()] = None) -> dict:  # type: ignore[valid-type]
    svc = _service(request)
    jobs = svc.store.jobs(offset, limit, status)
    return {"items": [_view(svc, j, request, points=False) for j in jobs],
            "total": svc.store.count_jobs(status), "offset": offset, "limit": limit}


@router.get("/{job_id}", summary="A job: status, progress point by point, results so far",
            responses={404: {"description": "no such job"}})
def get_job(job_id: JobId, request: Request) -> dict:
    svc = _service(request)
    return _view(svc, _job_or_404(svc, job_id), request)


@router.delete("/{job_id}", summary="Cancel a job (a running point stops promptly)",
               description="Only a client that submitted the job (by its client id: header "
                           "`X-Crackscope-Client` or cookie `crackscope_client`) may cancel it; "
                           "a job submitted without an id may be cancelled by anyone.",
               responses={403: {"description": "another client's job"},
                          404: {"description": "no such job"},
                          409: {"description": "the job has finished already"}})
def cancel_job(job_id: JobId, request: Request) -> dict:
    svc = _service(request)
    job = _job_or_404(svc, job_id)
    owners = svc.store.owners(job_id)
    if owners and client_id(request) not in owners:
        raise HTTPException(403, f"job {job_id} was submitted by another browser; only it "
                                 "can cancel the job")
    if job["status"] in ("done", "failed"):
        raise HTTPException(409, f"job {job_id} is {job['status']}; nothing to cancel")
    svc.runner.cancel(job_id)
    return _view(svc, _job_or_404(svc, job_id), request)


@router.get("/{job_id}/results.csv", summary="The job's points as CSV (results so far)",
            response_class=PlainTextResponse,
            responses={200: {"content": {"text/csv": {}}}, 404: {"description": "no such job"}})
def job_results_csv(job_id: JobId, request: Request) -> PlainTextResponse:
    svc = _service(request)
    view = job_view(svc.store, svc.runner, _job_or_404(svc, job_id))
    return PlainTextResponse(results_csv(view), media_type="text/csv",
                             headers={"Content-Disposition":
                                      f'attachment; filename="crackscope-{job_id}.csv"'})
