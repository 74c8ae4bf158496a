"""Fixtures of the sweep-job tests (helpers live in sweephelpers.py)."""

from __future__ import annotations

import pytest


@pytest.fixture
def job_env(tmp_path):
    """Environment of a jobs-enabled app on a fresh SQLite file; returns its Settings."""
    from crackscope.api.settings import Settings

    return Settings(db_path=tmp_path / "jobs.db", warmup=False, workers=2)
