"""The settings as a FastAPI dependency (``SettingsDep``); ``create_app`` binds the
app's own ``Settings`` to it, tests pass theirs.  The fields: ``crackscope/settings.py``."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends

from ..settings import REPO_ROOT, Settings, get_settings

SettingsDep = Annotated[Settings, Depends(get_settings)]

__all__ = ["REPO_ROOT", "Settings", "SettingsDep", "get_settings"]
