"""Fixtures of the sweep-job tests (helpers live in sweephelpers.py)."""

from __future__ import annotations

import pytest


@pytest.fixture
def job_env(monkeypatch, tmp_path):
    """Environment of a jobs-enabled app on a fresh SQLite file; returns its Settings."""
    from crackscope.api.settings import Settings

    monkeypatch.setenv("CRACKSCOPE_WORKERS", "2")
    db = tmp_path / "jobs.db"
    return Settings(db_path=db, warmup=False)
