"""A hidden tab stops its stream (Page Visibility) and picks its run up when shown again;
a paused run sends no frames."""

from __future__ import annotations

import pytest

from pagehelpers import open_page

pytestmark = [pytest.mark.browser, pytest.mark.timeout(90)]

HIDE = """(hidden) => {
    Object.defineProperty(document, 'hidden', { value: hidden, configurable: true });
    Object.defineProperty(document, 'visibilityState', { value: hidden ? 'hidden' : 'visible', configurable: true });
    document.dispatchEvent(new Event('visibilitychange'));
}"""


def test_hidden_tab_stops_its_stream(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?L=40&eps0=0.2&acc=preview&view=window", 1280, 800)
    page.wait_for_function("window.crackscope.play.state === 'running'", timeout=20_000)
    page.evaluate(HIDE, True)  # what the browser does when the tab goes to the background
    page.wait_for_function("window.crackscope.play.state === 'paused' && !window.crackscope.play.pending",
                           timeout=10_000)
    page.wait_for_timeout(500)
    n0 = page.evaluate("window.crackscope.frames")
    page.wait_for_timeout(2000)
    n1 = page.evaluate("window.crackscope.frames")
    assert n1 - n0 == 0, (n0, n1)  # no frames while hidden (was ~4 frames/s when paused)
    page.evaluate(HIDE, False)
    page.wait_for_function("window.crackscope.play.state === 'running'", timeout=10_000)
    page.wait_for_function(f"window.crackscope.frames > {n1 + 5}", timeout=10_000)
    page.close()
    assert not problems, problems
