"""The explorer page in real headless Chromium: load, play, slider, V–G point, URL, exports."""

from __future__ import annotations

import io
from urllib.parse import parse_qs, urlparse

import pytest
from PIL import Image

from pagehelpers import READY, open_page, watch

pytestmark = [pytest.mark.browser, pytest.mark.timeout(150)]

SETUP = "L=40&eps0=0.2&view=window&x=1.5&speed=1&acc=preview"


def test_explorer_plays_reads_out_plots_and_round_trips_the_url(live_server, chromium, artifacts):
    page, problems = open_page(chromium, f"{live_server}/?{SETUP}&paused=1", 1400, 900)
    # the URL's setup is in the controls
    assert page.input_value("#L") == "40"
    assert page.input_value("#eps0") == "0.2"
    assert page.is_checked("input[name=view][value=window]")
    assert page.input_value("#exaggeration") == "1.5"

    # asked to open paused: an unmistakable cue on the canvas starts the crack
    page.wait_for_selector("#cue", state="visible", timeout=10_000)
    assert page.text_content("#play") == "Play"
    before = page.evaluate("document.getElementById('network').toDataURL()")
    draws = page.evaluate("window.crackscope.view.draws")
    page.click("#cue")
    page.wait_for_function(f"window.crackscope.view.draws > {draws + 5}", timeout=20_000)
    assert page.is_hidden("#cue")
    after = page.evaluate("document.getElementById('network').toDataURL()")
    assert after != before
    page.wait_for_function("document.getElementById('stat-state').textContent === 'running'")
    assert page.text_content("#play") == "Pause"

    # a steady point appears on the V-G plot, labelled by its source, L/d and accuracy
    page.wait_for_function("window.crackscope.points().length > 0", timeout=40_000)
    page.wait_for_function(
        "document.getElementById('vg-plot').data.some(t => t.name === 'this run · L/d 40 · preview' && t.x.length)")

    # moving the slider (by keyboard) changes the read-out, the header and the URL
    read0 = page.text_content("#g-readout")
    page.focus("#eps0")
    for _ in range(20):
        page.keyboard.press("ArrowRight")
    read1 = page.text_content("#g-readout")
    assert read1 != read0 and read1.startswith("G/G0 = ")
    eps0 = float(page.input_value("#eps0"))
    assert eps0 == pytest.approx(0.21)
    assert f"G/G0 = {(eps0 / 0.35) ** 2:.4f}" in page.text_content("#message")
    page.wait_for_function(f"Math.abs(window.crackscope.setup().eps0 - {eps0}) < 1e-9")
    page.wait_for_function(  # the server's G/G0 read-out follows
        "document.getElementById('stat-g').textContent === "
        f"(({eps0} / 0.35) ** 2).toFixed(4)", timeout=10_000)  # as the slider's read-out
    q = parse_qs(urlparse(page.url).query)
    assert q["eps0"] == [str(eps0)] and q["L"] == ["40"] and q["view"] == ["window"]
    assert "paused" not in q  # a copied link plays
    page.screenshot(path=str(artifacts / "explorer.png"), full_page=True)

    # the URL reproduces the setup in a fresh page
    url = page.url
    page2 = chromium.new_page(viewport={"width": 390, "height": 844})  # phone-sized
    problems += watch(page2)
    page2.goto(url)
    page2.wait_for_function(READY, timeout=30_000)
    assert page2.input_value("#eps0") == str(eps0)
    assert page2.input_value("#L") == "40"
    assert page2.is_checked("input[name=view][value=window]")
    assert page2.evaluate("window.crackscope.started().params.eps0") == pytest.approx(eps0)
    assert page2.evaluate("document.documentElement.scrollWidth") <= 390
    page2.close()

    # exports: PNG with its colour bar and read-outs under the picture; CSV with provenance
    with page.expect_download() as dl:
        page.click("#export-png")
    assert dl.value.suggested_filename.endswith(".png")
    png = Image.open(dl.value.path())
    cw, ch = page.evaluate("[document.getElementById('network').width, document.getElementById('network').height]")
    assert png.size[0] >= cw and png.size[1] > ch + 40
    lines = page.evaluate("""async () => {
        const { figureLines } = await import('/src/views/captions.js');
        const c = window.crackscope;
        return figureLines(c.setup(), c.started(), c.lastStats());
    }""")
    text = " ".join(lines)
    for needle in ("ε0 = 0.21", f"G/G0 = {(0.21 / 0.35) ** 2:.4g}", "V/V0 = 0.", "t/τ = ", "L/d = 40"):
        assert needle in text, (needle, text)
    with page.expect_download() as dl:
        page.click("#export-csv")
    csv = open(dl.value.path()).read().splitlines()
    assert csv[0].startswith("source,job,segment,eps0,G_over_G0,V,V_err,V_over_V0,arrested,step_limited,"
                             "accuracy,dt,L_over_d") and len(csv) >= 2
    row = dict(zip(csv[0].split(","), csv[1].split(",")))
    assert row["source"] == "live" and row["accuracy"] == "preview" and row["L_over_d"] == "40"
    assert float(row["dt"]) > 0
    page.close()
    assert not problems, problems


def test_controls_are_labelled_and_keyboard_reachable(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?{SETUP}&paused=1", 1280, 800)
    page.wait_for_function("!document.getElementById('play').disabled")
    unlabelled = page.evaluate("""() => [...document.querySelectorAll('input, select, button')]
        .filter(e => !(e.labels && e.labels.length) && !e.getAttribute('aria-label')
                     && !(e.tagName === 'BUTTON' && e.textContent.trim()))
        .map(e => e.id || e.outerHTML)""")
    assert unlabelled == []
    reached = set()
    for _ in range(40):
        page.keyboard.press("Tab")
        reached.add(page.evaluate("document.activeElement.id"))
    assert {"play", "step", "reset", "scene", "eps0", "apply", "export-png", "zoom", "presenter"} <= reached
    # space on the page toggles play
    page.evaluate("document.activeElement.blur()")
    page.keyboard.press(" ")
    page.wait_for_function("document.getElementById('stat-state').textContent === 'running'",
                           timeout=10_000)
    page.close()
    assert not problems, problems


def test_presets_come_from_the_server(live_server, chromium):
    """The preset and accuracy lists are the server's; choosing a preset starts its parameters."""
    import httpx

    body = httpx.get(f"{live_server}/api/scenes").json()
    catalog = body["scenes"]
    page = chromium.new_page(viewport={"width": 1280, "height": 800})
    problems = watch(page)
    page.goto(f"{live_server}/?{SETUP}")
    page.wait_for_function("window.crackscope && window.crackscope.frames > 0", timeout=30_000)
    offered = page.evaluate("[...document.querySelectorAll('#scene option')].map(o => o.value)")
    assert offered == [""] + [n for n, sc in catalog.items() if not sc["effects"]]
    accuracies = page.evaluate("[...document.querySelectorAll('#accuracy option')].map(o => o.value)")
    assert accuracies == body["accuracy"]
    page.wait_for_selector("#jobs-panel form.jobs-form", timeout=10_000)
    sweep = page.evaluate("[...document.querySelectorAll('#jobs-panel select[name=param] option')]"
                          ".map(o => o.value)")
    assert sweep == page.evaluate("window.crackscope.hello.sweepable") and "eps0" in sweep
    shown = page.evaluate("[...document.querySelectorAll('#jobs-panel select[name=param] option')]"
                          ".map(o => o.textContent)")
    assert "ε0" in shown and "εc" in shown and "η" in shown and "eps0" not in shown, shown
    page.select_option("#scene", "arrest")
    page.wait_for_function("window.crackscope.started() && "
                           "window.crackscope.started().params.L === 100", timeout=30_000)
    started = page.evaluate("window.crackscope.started().params")
    assert started == pytest.approx(catalog["arrest"]["params"])
    assert page.text_content("#scene-note") == catalog["arrest"]["note"]
    assert "scene=arrest" in page.url
    page.close()
    assert not problems, problems
