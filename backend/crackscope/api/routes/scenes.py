"""GET /api/scenes: what the explorer page offers, from the engine's own tables: the
named presets (``crackscope/scenes/*.json``), the paper's parameters, the accuracy
presets and the one a live run uses when the page names none (``live_accuracy``)."""

from __future__ import annotations

from fastapi import APIRouter

from ...accuracy import PRESETS
from ...params import RunParams
from ...scene import preset_catalog
from ..settings import SettingsDep

router = APIRouter(prefix="/api", tags=["scenes"])


@router.get("/scenes", summary="The scene presets, the paper's parameters, the accuracy presets")
def scenes(settings: SettingsDep) -> dict:
    return {"defaults": RunParams().model_dump(), "scenes": preset_catalog(),
            "accuracy": list(PRESETS), "live_accuracy": settings.live_accuracy}
