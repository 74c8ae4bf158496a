import os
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


#: the browser the tests drive: CRACKSCOPE_CHROMIUM, else Debian's (scripts/setup.sh --test)
CHROMIUM = os.environ.get("CRACKSCOPE_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]
#: CRACKSCOPE_SKIP_BROWSER=1 deselects the browser tests, on purpose and said so
SKIP_BROWSER = os.environ.get("CRACKSCOPE_SKIP_BROWSER", "") not in ("", "0")
_DESELECTED: list[int] = []


@pytest.fixture(scope="session")
def chromium():
    """One headless Chromium for the whole session: Playwright's sync API
    holds its event loop open, so a second sync_playwright() in the same
    process would fail."""
    if not Path(CHROMIUM).exists():
        pytest.fail(f"no Chromium at {CHROMIUM}: install Debian's (scripts/setup.sh --test), "
                    "name one with CRACKSCOPE_CHROMIUM=/path/to/chromium, or deselect the "
                    "browser tests with CRACKSCOPE_SKIP_BROWSER=1")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield SuiteBrowser(browser)
        browser.close()


class SuiteBrowser:
    """The session's Chromium.  Its pages pass the page's Content-Security-Policy by
    default, because Playwright evaluates the tests' string predicates
    (``wait_for_function``) with ``eval``, which the policy refuses; ``strict=True``
    keeps the policy, for the tests of what it lets the page do."""

    def __init__(self, browser):
        self._browser = browser

    def new_page(self, *, strict: bool = False, **kw):
        return self._browser.new_page(bypass_csp=not strict, **kw)

    def new_context(self, *, strict: bool = False, **kw):
        return self._browser.new_context(bypass_csp=not strict, **kw)

    def __getattr__(self, name):
        return getattr(self._browser, name)


def pytest_collection_modifyitems(config, items):
    if not SKIP_BROWSER:
        return
    browser = [item for item in items if item.get_closest_marker("browser")]
    if browser:
        config.hook.pytest_deselected(items=browser)
        items[:] = [item for item in items if not item.get_closest_marker("browser")]
    _DESELECTED.append(len(browser))
    _say_deselected(config.pluginmanager.get_plugin("terminalreporter"))


def _say_deselected(terminal) -> None:
    if _DESELECTED and terminal is not None:
        terminal.write_line(
            f"CRACKSCOPE_SKIP_BROWSER is set: {_DESELECTED[0]} browser tests DESELECTED; "
            "the explorer's page is not tested in a browser", red=True, bold=True)


def pytest_terminal_summary(terminalreporter):
    _say_deselected(terminalreporter)


_WARM_UP_S: list[float] = []


@pytest.hookimpl(trylast=True)  # after pytest's header
def pytest_sessionstart(session):
    """The compiled kernels in numba's disk cache before any test starts: pool workers, Dask
    workers, servers and CLI subprocesses then load them instead of compiling them at the
    same time (processes compiling one function at once can leave a cache index pointing at
    another signature's code: a segfault on every later load), and no timed section pays a
    compile.  Here, not in a fixture: on a fresh clone the compile takes minutes on a loaded
    machine, and a fixture's would count against the first test's timeout.  Each kernel
    compiled is told on the terminal as it starts and ends."""
    if session.config.option.collectonly:
        return
    from crackscope.bench import warm_up_seconds
    from crackscope.jit import reporting_compiles
    from crackscope.live.session import warm_up

    terminal = session.config.pluginmanager.get_plugin("terminalreporter")
    say = terminal.write_line if terminal is not None else print
    say("crackscope: loading the compiled kernels (a first run after installing compiles "
        "them, a few minutes on 2 cores; the numba disk cache keeps them)")
    t0 = time.perf_counter()
    with reporting_compiles(lambda line: say(f"crackscope:   {line}")) as compiled:
        warm_up_seconds()
        warm_up()  # the live dtypes and the frame encoder
    _WARM_UP_S.append(time.perf_counter() - t0)
    say(f"crackscope: kernels ready in {_WARM_UP_S[0]:.1f} s ({compiled.count} compiled, "
        "the others loaded from the cache)")


@pytest.fixture(scope="session")
def warm_kernels() -> float:
    """Seconds the session's warm-up took (the kernels are warm before any test)."""
    return _WARM_UP_S[0] if _WARM_UP_S else 0.0


@pytest.fixture
def job_env(tmp_path):
    """Settings of a jobs-enabled app on a fresh SQLite file (helpers: jobhelpers.py)."""
    from crackscope.settings import Settings

    return Settings(db_path=tmp_path / "jobs.db", warmup=False, workers=2)
