"""A first start after installing, seen in Chromium: while a real server process with a
fresh numba cache compiles its kernels, the page keeps its compile note and its Play/Pause
button waits, disabled and saying so; the first frame brings the run's header and Pause."""

from __future__ import annotations

import pytest

from attackhelpers import running

pytestmark = [pytest.mark.slow, pytest.mark.browser, pytest.mark.timeout(900)]


def test_the_page_waits_for_the_kernels_and_says_so(tmp_path, chromium):
    env = {"CRACKSCOPE_WARMUP": "1", "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    with running(tmp_path, env) as server:
        page = chromium.new_page(viewport={"width": 1280, "height": 800})
        page.goto(f"{server.url}/?L=20&eps0=0.2&acc=preview")
        page.wait_for_function("window.crackscope && window.crackscope.hello", timeout=30_000)
        assert page.evaluate("window.crackscope.hello.kernels_ready") is False
        page.wait_for_timeout(3000)
        assert page.evaluate("window.crackscope.frames") == 0  # still compiling
        assert "compiling its kernels" in page.text_content("#message")
        assert page.text_content("#play") == "Waiting for kernels…" and page.is_disabled("#play")
        page.wait_for_function("window.crackscope.frames > 0", timeout=800_000)
        page.wait_for_function("document.getElementById('play').textContent === 'Pause'", timeout=10_000)
        assert page.is_enabled("#play")
        assert page.text_content("#message").startswith("ε0 = 0.2")
        page.close()
