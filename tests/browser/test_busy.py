"""Over the live cap the page waits, disabled, and joins by itself when a slot frees."""

from __future__ import annotations

import pytest

from crackscope.api.settings import Settings
from crackscope.api.testing import running_server

from pagehelpers import READY, watch

pytestmark = [pytest.mark.browser, pytest.mark.timeout(120)]

SETUP = "/?L=20&eps0=0.2&acc=preview&view=window"
DRIVING = ["#play", "#step", "#reset", "#eps0", "#scene", "#apply"]


def test_busy_page_is_disabled_then_joins_by_itself(chromium, tmp_path):
    with running_server(Settings(max_live=1, warmup=False, db_path=tmp_path / "j.db")) as (url, app):
        first = chromium.new_page(viewport={"width": 1280, "height": 800})
        problems = watch(first)
        first.goto(url + SETUP)
        first.wait_for_function(READY, timeout=30_000)

        second = chromium.new_page(viewport={"width": 1280, "height": 800})
        problems += watch(second)
        second.goto(url + SETUP)
        second.wait_for_function(
            "document.getElementById('message').dataset.kind === 'warn'"
            " && document.getElementById('message').textContent.includes('joins by itself')",
            timeout=20_000)
        assert "in use" in second.text_content("#message")
        for sel in DRIVING:
            assert second.is_disabled(sel), sel
        assert second.evaluate("window.crackscope.frames") == 0
        assert second.is_visible("#watch-form")  # it offers to watch a shared session meanwhile

        first.close()  # its slot frees: the waiting page takes it without a click
        second.wait_for_function(READY + " && !document.getElementById('play').disabled", timeout=20_000)
        second.wait_for_function("document.getElementById('stat-state').textContent === 'running'",
                                 timeout=10_000)
        for sel in DRIVING:
            assert second.is_enabled(sel), sel
        assert second.is_hidden("#watch-form")
        second.close()
    # the busy server closes the socket (code 1013): Chromium logs nothing else
    problems = [p for p in problems if "WebSocket" not in p]
    assert not problems, problems
