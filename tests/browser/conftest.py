"""Headless Chromium (Debian's /usr/bin/chromium) against a real uvicorn server."""

from __future__ import annotations

from pathlib import Path

import pytest

ARTIFACTS = Path(__file__).resolve().parents[2] / "artifacts"


@pytest.fixture(scope="session")
def live_server():
    from crackscope.api.settings import Settings
    from crackscope.api.testing import running_server

    # a closed presenter's share is held only briefly here, so that its slot frees for the next test
    with running_server(Settings(max_live=4, share_grace_s=5.0)) as (url, app):
        yield url


@pytest.fixture
def artifacts() -> Path:
    ARTIFACTS.mkdir(exist_ok=True)
    return ARTIFACTS
