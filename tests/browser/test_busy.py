"""Over the live cap a page waits in line, told its place, disabled, and joins by itself
when a slot frees."""

from __future__ import annotations

import pytest

from crackscope.api.settings import Settings
from crackscope.api.testing import running_server

from pagehelpers import READY, watch

pytestmark = [pytest.mark.browser, pytest.mark.timeout(120)]

SETUP = "/?L=20&eps0=0.2&acc=preview&view=window"
DRIVING = ["#play", "#step", "#reset", "#eps0", "#scene", "#apply"]


def test_busy_pages_wait_in_line_disabled_then_join_by_themselves(chromium, tmp_path):
    with running_server(Settings(max_live=1, max_live_per_client=3, warmup=False,
                                 db_path=tmp_path / "j.db")) as (url, app):
        first = chromium.new_page(viewport={"width": 1280, "height": 800})
        problems = watch(first)
        first.goto(url + SETUP)
        first.wait_for_function(READY, timeout=30_000)

        waiting = []
        for place in (1, 2):  # two more pages: numbers 1 and 2 in line
            page = chromium.new_page(viewport={"width": 1280, "height": 800})
            problems += watch(page)
            page.goto(url + SETUP)
            page.wait_for_function(
                "document.getElementById('message').dataset.kind === 'warn'"
                f" && document.getElementById('message').textContent.includes('number {place} of {place}')",
                timeout=20_000)
            waiting.append(page)
        second, third = waiting
        second.wait_for_function(  # it hears that one more waits behind it
            "document.getElementById('message').textContent.includes('number 1 of 2 in line')",
            timeout=10_000)
        assert "joins by itself" in second.text_content("#message")
        for sel in DRIVING:
            assert second.is_disabled(sel), sel
        assert second.evaluate("window.crackscope.frames") == 0
        assert second.is_visible("#watch-form")  # it offers to watch a shared session meanwhile
        # nothing describes a run that is not there
        assert "waits for a free simulation" in second.text_content("#caption")
        for stat in ("#stat-state", "#stat-g", "#stat-window", "#stat-x", "#stat-v"):
            assert second.text_content(stat) == "–", stat

        first.close()  # its slot frees: the first in line takes it without a click
        second.wait_for_function(READY + " && !document.getElementById('play').disabled", timeout=20_000)
        second.wait_for_function("document.getElementById('stat-state').textContent === 'running'",
                                 timeout=10_000)
        for sel in DRIVING:
            assert second.is_enabled(sel), sel
        assert second.is_hidden("#watch-form")
        assert "Lattice held still" not in second.text_content("#caption")  # view=window's own
        assert "whole simulated window" in second.text_content("#caption")
        # the other moves up, still waiting
        third.wait_for_function(
            "document.getElementById('message').textContent.includes('number 1 of 1 in line')",
            timeout=10_000)
        assert third.evaluate("window.crackscope.frames") == 0 and third.is_disabled("#play")
        second.close()
        third.wait_for_function(READY, timeout=20_000)
        third.close()
    problems = [p for p in problems if "WebSocket" not in p]
    assert not problems, problems
