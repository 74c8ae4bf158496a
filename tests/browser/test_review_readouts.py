"""Read-outs, exports and a viewer's controls as a teacher sees them: the V/V0 read-out's
label whole at every size, the jobs panel's label field whole, a PNG's lettering and
read-outs of one instant, a preset's accuracy in its box, an empty tip-opening plot that
says why, an ended shared session leaving nothing to export, a viewer's view controls
showing the presenter's view, and a first start that waits for the kernels saying so."""

from __future__ import annotations

import json
import re

import pytest

from pagehelpers import READY, job_point_js, open_page, share_and_watch

pytestmark = [pytest.mark.browser, pytest.mark.timeout(150)]

#: every read-out label (dt) whose text is cut: wider than its box, or its box than its cell
CUT_LABELS_JS = """() => [...document.querySelectorAll('.stats dt')]
  .filter((dt) => dt.scrollWidth > dt.clientWidth + 1 || dt.getBoundingClientRect().right > dt.parentElement.getBoundingClientRect().right + 1)
  .map((dt) => dt.textContent)"""


@pytest.mark.parametrize("query,w,h", [("present=1&", 1920, 1080), ("present=1&", 1280, 800), ("", 1280, 800),
                                       ("", 1920, 1080), ("", 390, 844)])
def test_the_speed_read_out_label_reads_whole(live_server, chromium, artifacts, query, w, h):
    page, problems = open_page(chromium, f"{live_server}/?{query}L=40&eps0=0.2&acc=preview", w, h)
    page.wait_for_function("document.getElementById('stat-v-note').textContent !== ''", timeout=20_000)
    # the longest note the page writes there, and no stats after it to overwrite it
    page.evaluate("window.crackscope.socket.close(); document.getElementById('stat-v-note').textContent = '· not yet steady'")
    assert page.evaluate(CUT_LABELS_JS) == []
    page.locator(".stats").screenshot(path=str(artifacts / f"readouts-{'presenter' if query else 'plain'}-{w}x{h}.png"))
    page.close()
    assert not problems, problems


def test_the_jobs_label_field_shows_its_placeholder_whole(live_server, chromium, artifacts):
    for w, h in ((1920, 1080), (390, 844)):
        page, problems = open_page(chromium, f"{live_server}/?L=40&eps0=0.2&acc=preview", w, h)
        field = page.wait_for_selector("#jobs-panel input[name=name]", timeout=10_000)
        room = page.evaluate("""(e) => {
            const cs = getComputedStyle(e);
            const ctx = document.createElement('canvas').getContext('2d');
            ctx.font = `${cs.fontSize} ${cs.fontFamily}`;
            return e.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight) - ctx.measureText(e.placeholder).width;
        }""", field)
        assert room >= 0, (w, room)
        page.locator("#jobs-panel").screenshot(path=str(artifacts / f"jobs-label-{w}x{h}.png"))
        page.close()
        assert not problems, problems


def test_the_png_read_outs_are_of_the_drawn_frame(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?L=40&eps0=0.25&acc=preview&view=tip", 1280, 800)
    page.wait_for_function("window.crackscope.lastStats() && window.crackscope.lastStats().x_tip > 60", timeout=20_000)
    for _ in range(5):  # while it runs: picture, its lettering and the read-outs of one instant
        label, lines, t = page.evaluate("""() => { const c = window.crackscope;
            return [c.view.label, c.figure(), (c.view.drawnFrame.t / (c.started().params.eta / c.started().params.E)).toPrecision(5)]; }""")
        tip = re.search(r"tip at column (\d+)", label).group(1)
        assert f"x_tip/d = {tip}" in lines[0] and f"t/τ = {t}" in lines[0], (label, lines)
        page.wait_for_timeout(150)
    with page.expect_download() as dl:
        page.click("#export-png")
    assert dl.value.suggested_filename.endswith(".png")
    page.close()
    assert not problems, problems


def test_the_arrest_preset_shows_its_accuracy_and_why_the_opening_plot_is_empty(live_server, chromium, artifacts):
    page, problems = open_page(chromium, f"{live_server}/?scene=arrest", 1280, 800)
    started = page.evaluate("window.crackscope.started().accuracy")
    assert started == "standard"  # the preset's (crackscope/scenes/arrest.json)
    assert page.input_value("#accuracy") == started
    page.wait_for_function("document.getElementById('stat-state').textContent === 'arrested'", timeout=60_000)
    page.wait_for_function("document.getElementById('profile-note').textContent !== ''", timeout=5_000)
    assert page.text_content("#profile-note") == "No tip advance: nothing to show."
    assert page.evaluate("window.crackscope.profile()") is None
    page.locator("#profile-plot").locator("xpath=..").screenshot(path=str(artifacts / "arrest-profile.png"))
    # chosen from the menu on a page started with another accuracy: the run and the box take the preset's
    page.goto(f"{live_server}/?L=40&eps0=0.2&acc=preview")
    page.wait_for_function(READY, timeout=20_000)
    page.select_option("#scene", "arrest")
    page.wait_for_function("window.crackscope.started() && window.crackscope.started().scene === 'arrest'", timeout=20_000)
    assert page.evaluate("window.crackscope.started().accuracy") == "standard" == page.input_value("#accuracy")
    page.close()
    assert not problems, problems


def share(live_server, chromium, query):
    return share_and_watch(chromium, f"{live_server}/?{query}", (1280, 800), "", (1280, 800))


#: a job's point on the viewer's V-G plot (it is not the ended run's, so it stays)
JOB_POINT_JS = job_point_js("j1", "a sweep", 100)

VG_JS = """() => document.getElementById('vg-plot').data.filter((t) => t.x.length && t.showlegend !== false).map((t) => t.name)"""


def test_a_viewer_after_the_presenter_left_keeps_nothing_of_its_run(live_server, chromium, artifacts):
    presenter, viewer, problems = share(live_server, chromium, "L=40&eps0=0.2&view=window&acc=preview")
    viewer.wait_for_function("window.crackscope.points().some((p) => p.source === 'live')", timeout=40_000)
    viewer.evaluate(JOB_POINT_JS)
    assert viewer.is_enabled("#export-png") and viewer.is_enabled("#export-csv")
    presenter.close()
    viewer.wait_for_function("document.getElementById('stat-state').textContent === 'ended'", timeout=10_000)
    viewer.wait_for_function("document.getElementById('export-png').disabled", timeout=5_000)
    viewer.wait_for_timeout(1500)  # a V-G redraw (at most one a second)
    names = viewer.evaluate(VG_JS)
    assert names == ["a sweep · L/d 100 · preview"], names  # no "this run", no "now (live…)"
    legend = viewer.evaluate("[...document.querySelectorAll('#vg-plot .legendtext, .plot-key')].map((e) => e.textContent).join(' | ')")
    assert "now (live" not in legend and "this run" not in legend, legend
    assert viewer.is_enabled("#export-csv")  # the job's point is still there to export
    viewer.evaluate("window.crackscope.vgPlot.points.clear()")
    viewer.wait_for_function("document.getElementById('export-csv').disabled", timeout=5_000)
    viewer.screenshot(path=str(artifacts / "viewer-ended.png"))
    viewer.close()
    assert not problems, problems


def test_a_viewers_view_controls_show_the_presenters_view(live_server, chromium, artifacts):
    presenter, viewer, problems = share(live_server, chromium, "eps0=0.25&view=window&acc=preview")  # L = 200: 160 columns of 501
    viewer.wait_for_function("document.querySelector('input[name=view][value=window]').checked", timeout=10_000)
    cover = viewer.evaluate("(() => { const f = window.crackscope.view.drawnFrame; return Math.round(f.gx * f.sx); })()")
    assert viewer.input_value("#span") == str(cover)
    for mode in ("tip", "lab"):
        presenter.check(f"input[name=view][value={mode}]")
        presenter.fill("#span", "160")
        presenter.dispatch_event("#span", "change")
        viewer.wait_for_function(f"document.querySelector('input[name=view][value={mode}]').checked", timeout=15_000)
        assert all(viewer.is_disabled(f"input[name=view][value={m}]") for m in ("lab", "tip", "window"))
        assert viewer.is_disabled("#span")
        viewer.wait_for_function("document.getElementById('span').value === '160'", timeout=10_000)
        viewer.locator("#controls").screenshot(path=str(artifacts / f"viewer-view-{mode}.png"))
    presenter.close()
    viewer.close()
    assert not problems, problems


def test_a_first_start_waits_for_the_kernels_and_says_so(live_server, chromium, artifacts):
    """The server's hello says its kernels are not ready and no frame comes for a while
    (as while they compile): the note stays and Play/Pause waits, then the run shows."""
    page = chromium.new_page(viewport={"width": 1280, "height": 800})
    held = {"on": True, "frames": []}

    def route(ws):
        held["ws"] = ws
        server = ws.connect_to_server()
        ws.on_message(lambda m: server.send(m))

        def down(m):
            if isinstance(m, str) and json.loads(m).get("type") == "hello":
                m = json.dumps({**json.loads(m), "kernels_ready": False})
            if held["on"] and not isinstance(m, str):
                held["frames"].append(m)
                return
            ws.send(m)
        server.on_message(down)

    page.route_web_socket(re.compile(r".*/ws/live.*"), route)
    page.goto(f"{live_server}/?L=40&eps0=0.2&acc=preview")
    page.wait_for_function("window.crackscope && window.crackscope.started()", timeout=20_000)
    page.wait_for_timeout(1500)
    assert "compiling its kernels" in page.text_content("#message")
    assert page.text_content("#play") == "Waiting for kernels…" and page.is_disabled("#play")
    page.screenshot(path=str(artifacts / "waiting-for-kernels.png"))
    held["on"] = False
    for m in held["frames"]:  # the server sends more once these are seen
        held["ws"].send(m)
    page.wait_for_function(READY, timeout=20_000)
    page.wait_for_function("document.getElementById('play').textContent === 'Pause'", timeout=5_000)
    assert page.is_enabled("#play")
    assert page.text_content("#message").startswith("ε0 = 0.2")
    page.close()
