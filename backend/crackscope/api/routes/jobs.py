"""/api/jobs: sweep jobs (submit, list, watch, cancel, CSV).

The routes reach the app's ``JobService`` (``sweeps/service.py``) through the
``get_jobs`` dependency, which ``create_app`` binds as it binds the settings.

A job belongs to the secret token of its submitter (``client.Tokens``): the browser's
cookie, else the token a submission without one is given (returned once, as ``token``,
and sent back as ``X-Crackscope-Token``).  Only that token cancels the job, and the list
holds only its own jobs; a job's id, which its owner may share, reads it.
"""

from __future__ import annotations

from typing import Annotated, Literal

from fastapi import APIRouter, Depends, HTTPException, Path, Query, Request, Response
from fastapi.responses import JSONResponse, PlainTextResponse

from .. import client as clients
from ...sweeps.views import job_view, results_csv
from ...sweeps.service import JobService
from ...sweeps.spec import SpecError, SweepSpec
from ...sweeps.store import STATUSES, QueueFull
from ..client import address_key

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


def _within_rate(request: Request, svc: Annotated[JobService, Depends(_writable)]) -> JobService:
    """Submits and cancels of one address: a token bucket (CRACKSCOPE_JOB_WRITES_PER_S)."""
    address = request.client.host if request.client else "unknown"
    rate = request.app.state.job_writes
    wait = rate.take(address)
    if wait is not None:
        raise HTTPException(429, f"too many submits and cancels from {address}: at most "
                                 f"{rate.rate:g} a second "
                                 "(CRACKSCOPE_JOB_WRITES_PER_S)",
                            headers={"Retry-After": str(max(1, round(wait)))})
    return svc


WritableJobsDep = Annotated[JobService, Depends(_within_rate)]


def _owner(request: Request) -> str | None:
    token = request.app.state.tokens.token(request)
    return clients.Tokens.owner(token) if token is not None else None


def _job_or_404(svc: JobService, job_id: str) -> dict:
    job = svc.store.job(job_id)
    if job is None:
        raise HTTPException(404, f"no job {job_id!r}")
    return job


def _view(svc: JobService, job: dict, owner: str | None, *, points: bool = True) -> dict:
    """A job's view, with ``mine``: did this client submit it (and so may cancel it)."""
    return {**job_view(svc.store, svc.runner, job, points=points),
            "mine": owner is not None and job.get("owner") == owner}


@router.post("", status_code=201, summary="Submit a sweep (idempotent: the same sweep is the same job)",
             responses={200: {"description": "an identical job exists: that job"},
                        201: {"description": "the new job"},
                        422: {"description": "a bad spec; `detail[].loc` names the field"},
                        429: {"description": "the queue is full"},
                        503: {"description": "jobs are not running, or this server "
                                            "stands by for another (read-only)"}})
def submit_job(spec: SweepSpec, svc: WritableJobsDep, request: Request, response: Response) -> dict:
    tokens = request.app.state.tokens
    token = tokens.token(request)
    issued = token is None
    if issued:
        token = tokens.issue()
    try:
        job, created = svc.runner.submit(spec, owner=clients.Tokens.owner(token),
                                         submitter=address_key(request))
    except SpecError as exc:
        return JSONResponse({"detail": [exc.as_detail()]}, status_code=422)
    except QueueFull as exc:
        return JSONResponse({"detail": str(exc)}, status_code=429,
                            headers={"Retry-After": "10"})
    response.status_code = 201 if created else 200
    response.headers["Location"] = f"/api/jobs/{job['id']}"
    view = _view(svc, job, clients.Tokens.owner(token))
    if issued:  # the only time it is told: the submitter's own secret
        clients.set_token_cookie(response, token)
        view["token"] = token
    return view


def kernels_loaded() -> bool:
    """Whether this server has compiled or loaded its kernels (its lifespan's warm-up or a
    live run did): the disk cache then holds them, and a job's worker here loads them in
    about a second instead of compiling them."""
    from ... import kernels

    return bool(kernels.advance.signatures)


@router.get("", summary="This client's jobs, newest first (paged)",
            description="Only the jobs of the asking client's token (cookie or "
                        "`X-Crackscope-Token`); without one, none.")
def list_jobs(svc: JobsDep, request: Request,
              offset: Annotated[int, Query(ge=0, le=1_000_000_000)] = 0,
              limit: Annotated[int, Query(ge=1, le=200)] = 20,
              status: Annotated[Literal[STATUSES] | None, Query()] = None) -> dict:  # type: ignore[valid-type]
    owner = _owner(request)
    jobs = svc.store.jobs(offset, limit, status, owner) if owner is not None else []
    total = svc.store.count_jobs(status, owner) if owner is not None else 0
    return {"items": [_view(svc, j, owner, points=False) for j in jobs],
            "total": total, "offset": offset, "limit": limit,
            "kernels_loaded": kernels_loaded()}


@router.get("/{job_id}", summary="A job: status, progress point by point, results so far",
            responses={404: {"description": "no such job"}})
def get_job(job_id: JobId, svc: JobsDep, request: Request) -> dict:
    return _view(svc, _job_or_404(svc, job_id), _owner(request))


@router.delete("/{job_id}", summary="Cancel a job (a running point stops promptly)",
               description="Only the client that submitted the job (its token: the "
                           "`crackscope_client` cookie, or the header `X-Crackscope-Token` "
                           "holding the `token` its submission returned) may cancel it.",
               responses={403: {"description": "another client's job"},
                          404: {"description": "no such job"},
                          409: {"description": "the job has finished already"},
                          429: {"description": "too many submits and cancels from this "
                                             "address (Retry-After)"},
                          503: {"description": "this server stands by for another "
                                              "(read-only)"}})
def cancel_job(job_id: JobId, svc: WritableJobsDep, request: Request) -> dict:
    job = _job_or_404(svc, job_id)
    owner = _owner(request)
    if owner is None or job.get("owner") != owner:
        raise HTTPException(403, f"job {job_id} belongs to another client; only its "
                                 "submitter (its cookie or X-Crackscope-Token) can cancel it")
    if job["status"] in ("done", "failed"):
        raise HTTPException(409, f"job {job_id} is {job['status']}; nothing to cancel")
    svc.runner.cancel(job_id)
    return _view(svc, _job_or_404(svc, job_id), owner)


@router.get("/{job_id}/results.csv", summary="The job's points as CSV (results so far)",
            response_class=PlainTextResponse,
            responses={200: {"content": {"text/csv": {}}}, 404: {"description": "no such job"}})
def job_results_csv(job_id: JobId, svc: JobsDep) -> PlainTextResponse:
    view = job_view(svc.store, svc.runner, _job_or_404(svc, job_id))
    return PlainTextResponse(results_csv(view), media_type="text/csv",
                             headers={"Content-Disposition":
                                      f'attachment; filename="crackscope-{job_id}.csv"'})
