"""When the presenter leaves, a viewer's page offers nothing that acts on the ended run: every
control of the panel disabled (but the V-G export of the job points that stay), no lower
bound of the ended run on the V-G plot, and one plain message that the presenter ended the share; its
URL and copied link keep the watch code."""

from __future__ import annotations

import pytest

from pagehelpers import CUT_OFF_JS, job_point_js, share_and_watch

pytestmark = [pytest.mark.browser, pytest.mark.timeout(120)]

#: a job's point at another L/d than the run's (100): its lower bound stays after the end
JOB_POINT_JS = job_point_js("end", "L = 200 sweep", 200)

#: the lower-bound lines and their labels on the V-G plot, as plotly holds them
BOUNDS_JS = """() => { const div = document.getElementById('vg-plot');
  return { lines: div.data.filter((t) => String(t.text || '').startsWith('lower bound')).map((t) => t.text),
           labels: div.layout.annotations.filter((a) => a.text.startsWith('2.4 d/L')).map((a) => a.text) }; }"""

#: the panel's controls a click still reaches
ENABLED_JS = """() => [...document.querySelectorAll('#controls button, #controls input, #controls select')]
  .filter((e) => !e.disabled).map((e) => e.id || e.name)"""


def test_an_ended_viewer_page_offers_nothing_that_acts_on_the_ended_run(live_server, chromium, artifacts):
    presenter, viewer, problems = share_and_watch(
        chromium, f"{live_server}/?L=100&eps0=0.2&acc=preview", (1280, 800), "", (1920, 1080))
    code = presenter.evaluate("window.crackscope.shareCode")
    viewer.evaluate(JOB_POINT_JS)
    viewer.wait_for_function(f"({BOUNDS_JS})().lines.some((t) => t.includes('L/d = 100'))", timeout=20_000)
    # while the presenter is there, the viewer zooms, exaggerates and copies the link itself
    assert sorted(viewer.evaluate(ENABLED_JS)) == ["copy-link", "exaggeration", "export-csv", "export-png", "zoom"]
    viewer.click("#copy-link")  # the link a viewer copies watches the shared session
    viewer.wait_for_function("/Link copied|watch=/.test(document.getElementById('message').textContent)", timeout=5_000)
    assert viewer.evaluate("new URLSearchParams(location.search).get('watch')") == code

    presenter.click("#end-share")
    viewer.wait_for_function("document.getElementById('stat-state').textContent === 'ended'", timeout=10_000)
    viewer.wait_for_function(f"!({BOUNDS_JS})().lines.some((t) => t.includes('L/d = 100'))", timeout=5_000)
    bounds = viewer.evaluate(BOUNDS_JS)
    assert bounds == {"lines": ["lower bound 2.4 d/L = 0.012 (L/d = 200)"], "labels": ["2.4 d/L<br>(L/d 200)"]}, bounds
    assert viewer.evaluate(ENABLED_JS) == ["export-csv"]  # the job point's CSV, nothing of the run
    assert viewer.text_content("#message") == "The presenter ended this shared session."
    assert viewer.get_attribute("#message", "data-kind") == "warn"
    for w, h in ((1920, 1080), (1280, 800), (390, 844)):
        viewer.set_viewport_size({"width": w, "height": h})
        viewer.wait_for_timeout(400)  # the plots relaid out
        viewer.screenshot(path=str(artifacts / f"viewer-ended-{w}x{h}.png"), full_page=w < 1000)
        assert not viewer.evaluate(CUT_OFF_JS), (w, h)
    viewer.set_viewport_size({"width": 1920, "height": 1080})
    viewer.click("#presenter")  # the page's own layout still changes; its plots' keys say nothing of the run
    keys_js = "[...document.querySelectorAll('.plot-key')].map((k) => k.textContent).join(' | ')"
    viewer.wait_for_function(f"{keys_js}.includes('L = 200 sweep')", timeout=5_000)  # the V-G plot redrawn
    keys = viewer.evaluate(keys_js)
    viewer.screenshot(path=str(artifacts / "viewer-ended-presenter-mode-1920x1080.png"))
    assert "now (live" not in keys and "waiting for" not in keys, keys
    viewer.click("#presenter")  # and back: the page is still a viewer's, its view width still not its own
    assert viewer.evaluate(ENABLED_JS) == ["export-csv"]
    assert viewer.evaluate("new URLSearchParams(location.search).get('watch')") == code
    presenter.close()
    viewer.close()
    problems = [p for p in problems if "WebSocket" not in p]
    assert not problems, problems
