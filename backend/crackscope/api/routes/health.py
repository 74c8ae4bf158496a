"""GET /api/health: liveness and the live-session count."""

from __future__ import annotations

from fastapi import APIRouter, Request

from ... import __version__
from ..settings import SettingsDep

router = APIRouter(prefix="/api", tags=["health"])


@router.get("/health", summary="Is the server up, and how busy is it")
async def health(request: Request, settings: SettingsDep) -> dict:
    live = request.app.state.live
    return {"status": "ok", "version": __version__,
            "live": {"active": live.active, "max": live.max_live, "threads": live.threads()},
            "frame_rate": settings.frame_rate,
            "jobs": getattr(request.app.state, "jobs", None) is not None,
            "jobs_service": _jobs_state(getattr(request.app.state, "jobs", None))}


def _jobs_state(svc) -> dict:
    """Whether this server runs the sweep jobs, stands by for another, or cannot."""
    if svc is None or svc.runner is None:
        return {"state": "off", "error": getattr(svc, "error", None)}
    lease = svc.runner.lease
    return {"state": "running" if lease.held else "standby", "run_by": lease.holder}
