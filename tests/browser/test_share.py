"""A presenter shares its run; a viewer tab follows its eps0, cannot drive, and is told
when the presenter leaves (its read-out then says "ended", never "running")."""

from __future__ import annotations

import pytest

from pagehelpers import READY, open_page

pytestmark = [pytest.mark.browser, pytest.mark.timeout(120)]

SETUP = "L=40&eps0=0.2&view=window&acc=preview"


def test_viewer_tab_follows_the_presenter(live_server, chromium):
    presenter, problems = open_page(chromium, f"{live_server}/?{SETUP}", 1280, 800)
    presenter.wait_for_function("!document.getElementById('share').disabled", timeout=20_000)
    presenter.click("#share")
    presenter.wait_for_function("window.crackscope.shareCode", timeout=10_000)
    code = presenter.evaluate("window.crackscope.shareCode")
    assert f"?watch={code}" in presenter.text_content("#message")

    viewer, more = open_page(chromium, f"{live_server}/?watch={code}", 390, 844)
    problems += more
    assert f"Watching shared session {code}" in viewer.text_content("#message")
    for sel in ("#play", "#eps0", "#scene", "#reset", "#apply", "#share"):
        assert viewer.is_disabled(sel), sel
    viewer.wait_for_function("window.crackscope.started() && window.crackscope.started().params.L === 40",
                             timeout=10_000)

    presenter.focus("#eps0")
    for _ in range(20):
        presenter.keyboard.press("ArrowRight")
    eps0 = float(presenter.input_value("#eps0"))
    assert eps0 == pytest.approx(0.21)
    viewer.wait_for_function(  # the picture and the slider of the viewer follow
        f"Math.abs(window.crackscope.view.drawnFrame.eps0 - {eps0}) < 1e-6"
        f" && Math.abs(Number(document.getElementById('eps0').value) - {eps0}) < 1e-6", timeout=10_000)
    assert viewer.evaluate("window.crackscope.socket.ready")

    # a preset change: the viewer's header names the new run, not the old one
    presenter.select_option("#scene", "arrest")
    label = presenter.evaluate("document.querySelector('#scene option[value=arrest]').textContent")
    viewer.wait_for_function(f"document.getElementById('message').textContent.includes({label!r})",
                             timeout=20_000)
    assert "ε0 = 0.04287" in viewer.text_content("#message")
    assert viewer.input_value("#scene") == "arrest"
    # the presenter moves that preset's eps0: the viewer no longer names the preset
    presenter.wait_for_function("!document.getElementById('eps0').disabled", timeout=20_000)
    presenter.focus("#eps0")
    for _ in range(5):
        presenter.keyboard.press("ArrowRight")
    viewer.wait_for_function("document.getElementById('scene').value === ''", timeout=20_000)
    assert label not in viewer.text_content("#message")

    presenter.close()
    viewer.wait_for_function(
        "document.getElementById('message').textContent.includes('presenter left')", timeout=10_000)
    assert viewer.text_content("#message").startswith("The presenter left")
    # nothing runs any more, and the read-out says so
    assert viewer.text_content("#stat-state") == "ended"
    assert viewer.is_disabled("#play")
    n = viewer.evaluate("window.crackscope.frames")
    viewer.wait_for_timeout(500)
    assert viewer.evaluate("window.crackscope.frames") == n
    viewer.close()
    problems = [p for p in problems if "WebSocket" not in p]
    assert not problems, problems


def test_a_viewer_at_a_laptops_size_gets_the_presenters_picture_and_a_clean_end(live_server, chromium, artifacts):
    """At the paper's L = 200 a viewer's frame (its canvas's size bucket) is as fine as the
    presenter's (whole columns, every row); when the presenter leaves, no read-out or
    preset note of the ended run stays beside the message."""
    presenter, problems = open_page(chromium, f"{live_server}/?scene=mid-regime&acc=preview", 1280, 800)
    presenter.wait_for_function("!document.getElementById('share').disabled", timeout=20_000)
    presenter.click("#share")
    presenter.wait_for_function("window.crackscope.shareCode", timeout=10_000)
    code = presenter.evaluate("window.crackscope.shareCode")
    viewer, more = open_page(chromium, f"{live_server}/?watch={code}", 1280, 800)
    problems += more
    viewer.wait_for_function("window.crackscope.view.drawnFrame && window.crackscope.started()", timeout=10_000)
    viewer.wait_for_timeout(1000)  # frames of its own size bucket by now
    frame = "(() => { const f = window.crackscope.view.drawnFrame; return [f.sx, f.gy, f.gx]; })()"
    ours, theirs = presenter.evaluate(frame), viewer.evaluate(frame)
    viewer.screenshot(path=str(artifacts / "viewer-1280x800.png"))
    assert theirs[:2] == ours[:2] == [1, 201], (ours, theirs)
    assert viewer.text_content("#scene-note") != "" and viewer.text_content("#stat-x") != "–"

    presenter.close()
    viewer.wait_for_function(
        "document.getElementById('message').textContent.startsWith('The presenter left')", timeout=10_000)
    viewer.wait_for_timeout(600)  # frames already on their way are not drawn either
    for sel in ("#stat-t", "#stat-x", "#stat-v", "#stat-g", "#stat-breaks", "#stat-window"):
        assert viewer.text_content(sel) == "–", sel
    assert viewer.text_content("#scene-note") == "" and viewer.text_content("#stat-state") == "ended"
    viewer.screenshot(path=str(artifacts / "viewer-ended.png"))
    viewer.close()
    problems = [p for p in problems if "WebSocket" not in p]
    assert not problems, problems
