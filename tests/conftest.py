import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from crackscope.params import RunParams


@pytest.fixture
def small():
    """A small strip that runs in well under a second."""
    return RunParams(L=20, W=120, a0=30, eps0=0.2)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


@pytest.fixture(scope="session")
def chromium():
    """One headless Debian Chromium for the whole session: Playwright's sync API
    holds its event loop open, so a second sync_playwright() in the same
    process would fail."""
    if not Path(CHROMIUM).exists() and not shutil.which("chromium"):
        pytest.fail("Debian chromium is not installed (apt-get install -y chromium)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield browser
        browser.close()


_WARM_UP_S: list[float] = []


def pytest_sessionstart(session):
    """The compiled kernels in numba's disk cache before any test starts: pool workers, Dask
    workers, servers and CLI subprocesses then load them instead of compiling them at the
    same time (processes compiling one function at once can leave a cache index pointing at
    another signature's code: a segfault on every later load), and no timed section pays a
    compile.  Here, not in a fixture: on a fresh clone the compile takes minutes on a loaded
    machine, and a fixture's would count against the first test's timeout."""
    if session.config.option.collectonly:
        return
    from crackscope.bench import warm_up_seconds
    from crackscope.live.session import warm_up

    t0 = time.perf_counter()
    warm_up_seconds()
    warm_up()  # the live dtypes and the frame encoder
    _WARM_UP_S.append(time.perf_counter() - t0)


@pytest.fixture(scope="session")
def warm_kernels() -> float:
    """Seconds the session's warm-up took (the kernels are warm before any test)."""
    return _WARM_UP_S[0] if _WARM_UP_S else 0.0


@pytest.fixture
def job_env(tmp_path):
    """Settings of a jobs-enabled app on a fresh SQLite file (helpers: jobhelpers.py)."""
    from crackscope.settings import Settings

    return Settings(db_path=tmp_path / "jobs.db", warmup=False, workers=2)
