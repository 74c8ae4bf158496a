"""A presenter shares its run; a viewer tab follows its eps0, cannot drive, and is told
when the presenter ends the share (its read-out then says "ended", never "running")."""

from __future__ import annotations

import pytest

from pagehelpers import READY, open_page, share_and_watch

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
    assert presenter.input_value("#scene") == ""  # the presenter's own menu says custom too

    presenter.click("#end-share")  # the share ends when its presenter ends it
    viewer.wait_for_function(
        "document.getElementById('message').textContent.includes('presenter ended')", timeout=10_000)
    assert viewer.text_content("#message").startswith("The presenter ended")
    presenter.close()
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
    presenter, viewer, problems = share_and_watch(
        chromium, f"{live_server}/?scene=mid-regime&acc=preview", (1280, 800), "", (1280, 800))
    viewer.wait_for_function("window.crackscope.view.drawnFrame && window.crackscope.started()", timeout=10_000)
    viewer.wait_for_timeout(1000)  # frames of its own size bucket by now
    frame = "(() => { const f = window.crackscope.view.drawnFrame; return [f.sx, f.gy, f.gx]; })()"
    ours, theirs = presenter.evaluate(frame), viewer.evaluate(frame)
    viewer.screenshot(path=str(artifacts / "viewer-1280x800.png"))
    assert theirs[:2] == ours[:2] == [1, 201], (ours, theirs)
    assert viewer.text_content("#scene-note") != "" and viewer.text_content("#stat-x") != "–"

    presenter.click("#end-share")
    viewer.wait_for_function(
        "document.getElementById('message').textContent.startsWith('The presenter ended')", timeout=10_000)
    viewer.wait_for_timeout(600)  # frames already on their way are not drawn either
    for sel in ("#stat-t", "#stat-x", "#stat-v", "#stat-g", "#stat-breaks", "#stat-window"):
        assert viewer.text_content(sel) == "–", sel
    assert viewer.text_content("#scene-note") == "" and viewer.text_content("#stat-state") == "ended"
    viewer.screenshot(path=str(artifacts / "viewer-ended.png"))
    presenter.close()
    viewer.close()
    problems = [p for p in problems if "WebSocket" not in p]
    assert not problems, problems


#: the cells' aspect on the canvas (1: as wide as tall), the canvas's CSS box and the menus
PICTURE_JS = """() => {
  const v = window.crackscope.view, g = v.lastGeom, f = v.drawnFrame, st = window.crackscope.started();
  const r = document.getElementById('network').getBoundingClientRect();
  return { aspect: g.kx / (g.ky * st.params.d * (1 + g.X * f.eps0)), cols: g.cols, box: [r.width, r.height],
           scene: document.getElementById('scene').value, message: document.getElementById('message').textContent };
}"""


def test_a_viewer_names_the_run_as_it_is_keeps_square_cells_and_shows_no_run_when_it_ends(
        live_server, chromium, artifacts):
    """A presenter's custom run at a preset's eps0 is named custom on the viewer's page; a
    presenter-mode viewer at another screen's aspect draws the presenter's columns with
    square cells; once the presenter leaves, no control shows the old run's eps0 or preset."""
    presenter, viewer, problems = share_and_watch(
        chromium, f"{live_server}/?present=1&eps0=0.2&acc=preview", (1280, 800), "&present=1", (1920, 1080))
    assert presenter.evaluate("window.crackscope.started().scene") is None
    viewer.wait_for_function("window.crackscope.started() && window.crackscope.view.lastGeom", timeout=20_000)
    viewer.wait_for_timeout(1500)  # its canvas refitted to the presenter's columns
    got, ours = viewer.evaluate(PICTURE_JS), presenter.evaluate(PICTURE_JS)
    viewer.screenshot(path=str(artifacts / "viewer-presenter-mode-1920x1080.png"))
    presenter.screenshot(path=str(artifacts / "presenter-shared-1280x800.png"))
    assert got["scene"] == ours["scene"] == "", (got, ours)
    label = presenter.evaluate("document.querySelector('#scene option[value=\"mid-regime\"]').textContent")
    assert label not in got["message"], got
    assert 0.95 <= got["aspect"] <= 1.05 and 0.95 <= ours["aspect"] <= 1.05, (got, ours)
    assert abs(got["cols"] - ours["cols"]) <= 0.02 * ours["cols"], (got, ours)

    # the same eps0 chosen as the preset: both pages name it, until its eps0 moves
    presenter.select_option("#scene", "mid-regime")
    viewer.wait_for_function("document.getElementById('scene').value === 'mid-regime'", timeout=20_000)
    assert label in viewer.text_content("#message")
    presenter.wait_for_function("!document.getElementById('eps0').disabled", timeout=20_000)
    presenter.focus("#eps0")
    presenter.keyboard.press("ArrowRight")
    viewer.wait_for_function("document.getElementById('scene').value === ''", timeout=20_000)
    assert presenter.input_value("#scene") == "" and label not in viewer.text_content("#message")

    presenter.close()
    viewer.wait_for_function("document.getElementById('stat-state').textContent === 'ended'", timeout=10_000)
    blank = viewer.evaluate("""() => ({
      scene: document.getElementById('scene').selectedIndex, eps0: document.getElementById('eps0-value').value,
      slider: getComputedStyle(document.getElementById('eps0')).visibility,
      g: document.getElementById('g-readout').textContent, L: document.getElementById('L').value })""")
    viewer.screenshot(path=str(artifacts / "viewer-presenter-mode-ended.png"))
    assert blank == {"scene": -1, "eps0": "", "slider": "hidden", "g": "G/G0 = –", "L": ""}, blank
    viewer.close()
    problems = [p for p in problems if "WebSocket" not in p]
    assert not problems, problems


def test_a_presenter_mode_viewer_of_a_plain_presenter_fills_its_box(live_server, chromium, artifacts):
    """A presenter outside presenter mode shows 240 of its columns; a viewer in presenter mode
    at a projector's size draws them across its picture's box (as a plain page does), not as
    a narrow picture of square cells beside a blank."""
    presenter, viewer, problems = share_and_watch(
        chromium, f"{live_server}/?acc=preview", (1280, 800), "&present=1", (1920, 1080))
    viewer.wait_for_function("window.crackscope.started() && window.crackscope.view.lastGeom", timeout=20_000)
    viewer.wait_for_timeout(1500)  # its canvas refitted to the presenter's columns
    got = viewer.evaluate(PICTURE_JS)
    width = viewer.evaluate("[document.getElementById('network').clientWidth,"
                            " document.querySelector('.canvas-box').clientWidth]")
    viewer.screenshot(path=str(artifacts / "viewer-presenter-mode-of-plain-presenter-1920x1080.png"))
    assert abs(got["cols"] - 240) <= 5, got
    assert width[0] >= width[1] - 2, (width, got)
    presenter.close()
    viewer.close()
    problems = [p for p in problems if "WebSocket" not in p]
    assert not problems, problems
