"""GET /api/health: liveness and the live-session count."""

from __future__ import annotations

import asyncio
from typing import Annotated

from fastapi import APIRouter, Depends, Request

from ... import __version__
from ...sweeps.service import JobService
from ..settings import SettingsDep
from .jobs import get_jobs, kernels_loaded
from .livesocket import TaskCount

router = APIRouter(prefix="/api", tags=["health"])


@router.get("/health", summary="Is the server up, and how busy is it")
async def health(request: Request, settings: SettingsDep,
                 jobs: Annotated[JobService | None, Depends(get_jobs)]) -> dict:
    live, state = request.app.state.live, request.app.state
    guard = getattr(state, "connections", None)
    return {"status": "ok", "version": __version__,
            "live": {"active": live.active, "max": live.max_live, "threads": live.threads(),
                     "waiting": len(state.waiting), "connection_tasks": TaskCount.alive,
                     "shares": len(state.shares.shares), "viewers": state.shares.viewers},
            "connections": guard.figures() if guard is not None else None,
            "tasks": len(asyncio.all_tasks()),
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
