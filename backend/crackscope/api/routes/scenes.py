"""GET /api/scenes: the named presets (``crackscope/scenes/*.json``) and the paper's
defaults, as the explorer page lists them."""

from __future__ import annotations

from fastapi import APIRouter

from ...params import RunParams
from ...scene import preset_catalog

router = APIRouter(prefix="/api", tags=["scenes"])


@router.get("/scenes", summary="The named scene presets and the paper's parameters")
def scenes() -> dict:
    return {"defaults": RunParams().model_dump(), "scenes": preset_catalog()}
