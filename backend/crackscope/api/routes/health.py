"""GET /api/health: liveness and the live-session count."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Depends, Request

from ... import __version__
from ...sweeps.service import JobService
from ..settings import SettingsDep
from .jobs import get_jobs, kernels_loaded

router = APIRouter(prefix="/api", tags=["health"])


@router.get("/health", summary="Is the server up, and how busy is it")
async def health(request: Request, settings: SettingsDep,
                 jobs: Annotated[JobService | None, Depends(get_jobs)]) -> dict:
    live = request.app.state.live
    return {"status": "ok", "version": __version__,
            "live": {"active": live.active, "max": live.max_live, "threads": live.threads(),
                     "waiting": len(request.app.state.waiting)},
            "frame_rate": settings.frame_rate,
            "jobs": jobs is not None,
            "jobs_service": _jobs_state(jobs),
            "kernels_loaded": kernels_loaded()}


def _jobs_state(svc) -> dict:
    """Whether this server runs the sweep jobs, stands by for another, or cannot."""
    if svc is None or svc.runner is None:
        return {"state": "off", "error": getattr(svc, "error", None)}
    lease = svc.runner.lease
    return {"state": "running" if lease.held else "standby", "run_by": lease.holder_id,
            "read_only": not lease.held, "message": svc.read_only_reason()}
