"""/api/jobs: sweep jobs (submit, list, watch, cancel, CSV).

The routes reach the app's ``JobService`` (``sweeps/service.py``) through the
``get_jobs`` dependency, which ``create_app`` binds as it binds the settings.
"""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Depends, HTTPException, Path, Query, Request, Response
from fastapi.responses import JSONResponse, PlainTextResponse

from ...sweeps.views import job_view, results_csv
from ...sweeps.service import JobService
from ...sweeps.spec import SpecError, SweepSpec
from ...sweeps.store import STATUSES, QueueFull
from ..client import client_id, limit_key

router = APIRouter(prefix="/api/jobs", tags=["jobs"])

JobId = Annotated[str, Path(min_length=1, max_length=64, description="job id")]
ERR = {"content": {"application/json": {}}}


def get_jobs() -> JobService | None:
    """The app's job service (``create_app`` binds it); None: this app has none."""
    return None


def _running(svc: Annotated[JobService | None, Depends(get_jobs)]) -> JobService:
    if svc is None or svc.runner is None:
        why = svc.error if svc is not None else None
        raise HTTPException(503, "sweep jobs are not running on this server"
                                 + (f": {why}" if why else ""))
    return svc


JobsDep = Annotated[JobService, Depends(_running)]


def _writable(svc: JobsDep) -> JobService:
    """This server holds the job lease of its database; a standby server only reads."""
    why = svc.read_only_reason()
    if why is not None:
        raise HTTPException(503, why)
    return svc


WritableJobsDep = Annotated[JobService, Depends(_writable)]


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
                        503: {"description": "jobs are not running, or this server "
                                            "stands by for another (read-only)"}})
def submit_job(spec: SweepSpec, svc: WritableJobsDep, request: Request, response: Response) -> dict:
    try:
        job, created = svc.runner.submit(spec, client=client_id(request),
                                         submitter=limit_key(request))
    except SpecError as exc:
        return JSONResponse({"detail": [exc.as_detail()]}, status_code=422)
    except QueueFull as exc:
        return JSONResponse({"detail": str(exc)}, status_code=429,
                            headers={"Retry-After": "10"})
    response.status_code = 201 if created else 200
    response.headers["Location"] = f"/api/jobs/{job['id']}"
    return _view(svc, job, request)


def kernels_loaded() -> bool:
    """Whether this server has compiled or loaded its kernels (its lifespan's warm-up or a
    live run did): the disk cache then holds them, and a job's worker here loads them in
    about a second instead of compiling them."""
    from ... import kernels

    return bool(kernels.advance.signatures)


@router.get("", summary="Jobs, newest first (paged)")
def list_jobs(svc: JobsDep, request: Request,
              offset: Annotated[int, Query(ge=0, le=1_000_000_000)] = 0,
              limit: Annotated[int, Query(ge=1, le=200)] = 20,
              status: Annotated[Literal[STATUSES] | None, Query()] = None) -> dict:  # type: ignore[valid-type]
    jobs = svc.store.jobs(offset, limit, status)
    return {"items": [_view(svc, j, request, points=False) for j in jobs],
            "total": svc.store.count_jobs(status), "offset": offset, "limit": limit,
            "kernels_loaded": kernels_loaded()}


@router.get("/{job_id}", summary="A job: status, progress point by point, results so far",
            responses={404: {"description": "no such job"}})
def get_job(job_id: JobId, svc: JobsDep, request: Request) -> dict:
    return _view(svc, _job_or_404(svc, job_id), request)


@router.delete("/{job_id}", summary="Cancel a job (a running point stops promptly)",
               description="Only a client that submitted the job (by its client id: header "
                           "`X-Crackscope-Client` or cookie `crackscope_client`) may cancel it; "
                           "a job submitted without an id may be cancelled by anyone.",
               responses={403: {"description": "another client's job"},
                          404: {"description": "no such job"},
                          409: {"description": "the job has finished already"},
                          503: {"description": "this server stands by for another "
                                              "(read-only)"}})
def cancel_job(job_id: JobId, svc: WritableJobsDep, request: Request) -> dict:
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
def job_results_csv(job_id: JobId, svc: JobsDep) -> PlainTextResponse:
    view = job_view(svc.store, svc.runner, _job_or_404(svc, job_id))
    return PlainTextResponse(results_csv(view), media_type="text/csv",
                             headers={"Content-Disposition":
                                      f'attachment; filename="crackscope-{job_id}.csv"'})
