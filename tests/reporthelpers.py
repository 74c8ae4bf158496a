"""The toy reproduction (plan TINY) made once per test session and shared by the tests
that read a report: the reuse test, the ``--only`` test and the report's browser test."""

from __future__ import annotations

import atexit
import functools
import shutil
import tempfile
from pathlib import Path


@functools.cache
def tiny_report() -> tuple[Path, Path, dict]:
    """(report folder, store, numbers.json's document) of TINY made on an empty store."""
    from crackscope.reproduce import run_reproduction
    from crackscope.reproduce.plan import TINY

    root = Path(tempfile.mkdtemp(prefix="crackscope-tiny-report-"))
    atexit.register(shutil.rmtree, root, True)
    out, store = root / "report", root / "store.db"
    doc = run_reproduction(TINY, out, store, workers=1, quiet=True)
    return out, store, doc
