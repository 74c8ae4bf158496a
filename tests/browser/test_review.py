"""A teacher's review, item by item: read-outs follow the slider at once, a preset's eps0 is
shown rounded, tick labels are plain numbers."""

from __future__ import annotations

import re

import pytest

from pagehelpers import READY, open_page, watch

pytestmark = [pytest.mark.browser, pytest.mark.timeout(120)]


def test_every_g_readout_follows_the_slider_at_once(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?L=40&eps0=0.2&acc=preview", 1280, 800)
    page.wait_for_function("document.getElementById('stat-g').textContent !== '–'", timeout=20_000)
    page.focus("#eps0")
    for _ in range(30):
        page.keyboard.press("ArrowRight")
        # in the same tick as the slider: the control's read-out, the strip and the header
        got = page.evaluate("""() => [Number(document.getElementById('eps0').value),
            document.getElementById('g-readout').textContent, document.getElementById('stat-g').textContent,
            document.getElementById('message').textContent]""")
        eps0, readout, strip, header = got
        g = (eps0 / 0.35) ** 2
        assert readout == f"G/G0 = {g:.4f}" and float(strip) == pytest.approx(g, rel=2e-3), got
        assert f"G/G0 = {g:.4f}" in header, got
    page.wait_for_timeout(600)  # stats sent before the last move do not put an old value back
    assert float(page.text_content("#stat-g")) == pytest.approx(g, rel=2e-3)
    page.close()
    assert not problems, problems


def test_a_presets_eps0_is_shown_rounded(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?scene=arrest", 1280, 800)
    page.wait_for_function("window.crackscope.started()", timeout=20_000)
    exact = page.evaluate("window.crackscope.started().params.eps0")
    assert len(repr(exact)) > 8  # the preset's eps0 has many digits
    shown = page.input_value("#eps0-value")
    header = page.text_content("#message")
    assert shown == str(float(f"{exact:.4g}")), shown
    assert re.search(r"ε0 = 0\.04287\b", header) or f"ε0 = {float(f'{exact:.4g}')}" in header, header
    assert repr(exact) not in header
    page.close()
    assert not problems, problems


def test_tick_labels_are_plain_numbers(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?L=40&eps0=0.3&acc=preview", 1280, 800)
    page.wait_for_function("window.crackscope.lastStats() && window.crackscope.lastStats().x_tip > 2000",
                           timeout=60_000)
    page.wait_for_timeout(1500)  # the tip plot's next redraw
    ticks = page.evaluate("[...document.querySelectorAll('#tip-plot .xtick text, #tip-plot .ytick text')]"
                          ".map(t => t.textContent)")
    assert ticks and not any("×" in t or "10" in t and "\u2070" <= t[-1] <= "\u2079" for t in ticks), ticks
    page.close()
    assert not problems, problems


def test_a_typed_eps0_past_eps_c_is_clamped_with_the_rule_named(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?L=40&eps0=0.2&acc=preview", 1280, 800)
    page.wait_for_function("!document.getElementById('eps0-value').disabled", timeout=20_000)
    page.fill("#eps0-value", "0.5")
    page.press("#eps0-value", "Enter")
    box = float(page.input_value("#eps0-value"))
    readout = page.text_content("#g-readout")
    note = page.text_content("#eps0-note")  # stays while the header moves on (a crack near εc may shatter)
    assert box == float(page.input_value("#eps0")) < 0.35, box  # box and slider end at one value
    assert readout == f"G/G0 = {(box / 0.35) ** 2:.4f}", (box, readout)
    assert "ε0 = 0.5 is not below εc" in note and "ε0 < εc" in note and f"set to {box:g}" in note, note
    page.wait_for_function(f"Math.abs(window.crackscope.view.drawnFrame.eps0 - {box}) < 1e-6",
                           timeout=10_000)
    page.fill("#eps0-value", "0.3")
    page.press("#eps0-value", "Enter")
    assert page.text_content("#eps0-note") == "" and not page.is_visible("#eps0-note")
    page.fill("#eps0-value", "0.5")
    page.press("#eps0-value", "Enter")
    page.select_option("#scene", "arrest")  # a preset sets its own ε0: the note goes
    assert page.text_content("#eps0-note") == "" and not page.is_visible("#eps0-note")
    page.close()
    assert not problems, problems


def test_one_g_for_a_preset_and_no_steadiness_beside_arrested(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?scene=arrest", 1280, 800)
    page.wait_for_function("document.getElementById('stat-state').textContent === 'arrested'",
                           timeout=60_000)
    exact = page.evaluate("window.crackscope.started().params.eps0")
    g = (exact / 0.35) ** 2
    assert page.text_content("#g-readout").startswith(f"G/G0 = {g:.4f}")  # 0.0150, not 0.0151
    assert float(page.text_content("#stat-g")) == pytest.approx(g, rel=1e-3)
    assert f"G/G0 = {g:.4g}" in page.text_content("#message")  # the arrest, said by the server
    assert page.text_content("#stat-v") == "0"
    assert "steady" not in page.text_content("#stat-v-note")
    page.close()
    assert not problems, problems


def test_canvas_lettering_agrees_with_the_read_outs(live_server, chromium):
    """The lab view shows the columns asked for, the x_tip read-out is the drawn frame's tip,
    and every column number on the canvas is drawn whole."""
    page, problems = open_page(chromium, f"{live_server}/?eps0=0.25&acc=preview&span=240", 1280, 800)
    page.wait_for_function("window.crackscope.lastStats() && window.crackscope.lastStats().x_tip > 450",
                           timeout=60_000)
    for _ in range(5):
        got = page.evaluate("""() => new Promise((done) => requestAnimationFrame(() => {
            const v = window.crackscope.view;
            done({ tip: v.drawnFrame.tip, readout: document.getElementById('stat-x').textContent,
                   cols: v.lastGeom.cols, width: v.canvas.width, labels: v.columnLabels });
        }))""")
        assert got["readout"] == str(got["tip"]), got
        assert got["cols"] == 240, got
        assert got["labels"], got
        for text, left, right in got["labels"]:
            assert 0 <= left and right <= got["width"] and int(text) % 5 == 0, got
        page.wait_for_timeout(300)
    page.close()
    assert not problems, problems


@pytest.mark.parametrize("present", ["", "&present=1"])
def test_a_presets_eps0_box_shows_its_whole_value(live_server, chromium, present):
    for w, h in [(1920, 1080), (1280, 800), (390, 844)]:
        page, problems = open_page(chromium, f"{live_server}/?scene=arrest{present}", w, h)
        page.wait_for_function("window.crackscope.started()", timeout=20_000)
        got = page.evaluate("""() => { const b = document.getElementById('eps0-value');
            return [b.value, b.scrollWidth, b.clientWidth]; }""")
        assert got[0] == "0.04287" and got[1] <= got[2], (w, h, got)  # nothing of it scrolled away
        page.close()
        assert not problems, problems


def test_the_live_star_is_drawn_over_every_point(live_server, chromium, artifacts):
    page, problems = open_page(chromium, f"{live_server}/?L=40&eps0=0.2&acc=preview", 1280, 800)
    page.wait_for_function("window.crackscope.vgPlot.live", timeout=30_000)
    got = page.evaluate("""() => { const vg = window.crackscope.vgPlot, l = vg.live;
        for (const acc of ['precise', 'standard']) vg.upsert({ segment: `job:same:${acc}`, source: 'job', job: `same-${acc}`,
          accuracy: acc, eps0: 0.2, G_over_G0: l.g, V: l.v, V_err: 0, V_over_V0: l.v, arrested: false,
          params: { E: 100, eta: 80, eps_c: 0.35, d: 1, L: 40, W: 320, a0: 80, eps0: 0.2 } });
        vg.draw();
        const data = document.getElementById('vg-plot').data;
        const sizes = data.filter((t) => t.marker && t.name && !t.name.startsWith('now')).map((t) => t.marker.size);
        return { last: data[data.length - 1].name, star: data[data.length - 1].marker.size, sizes,
                 order: [...document.querySelectorAll('#vg-plot .scatterlayer .trace')].map((t) => !!t.querySelector('.point')) }; }""")
    page.locator("#vg-plot").screenshot(path=str(artifacts / "vg-star-over-points.png"))
    assert got["last"].startswith("now") and got["order"][-1], got  # drawn last, over points and lines
    assert got["star"] >= 1.3 * max(got["sizes"]), got  # and larger than the largest point under it
    page.close()
    assert not problems, problems


def test_the_colour_bar_keeps_its_ends_on_a_phone(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?acc=preview", 390, 844)
    rows = page.evaluate("""[...document.querySelector('.legend > .scale').children]
        .map((e) => [e.textContent, Math.round(e.getBoundingClientRect().top), Math.round(e.getBoundingClientRect().bottom)])""")
    assert [t for t, _, _ in rows] == ["bond strain / εc: 0", "", "1 (breaks)"], rows
    tops = [top for _, top, _ in rows]
    assert max(tops) - min(tops) <= 4, rows  # "1 (breaks)" on the bar's line
    page.close()
    assert not problems, problems


def test_a_phone_at_three_device_pixels_draws_its_canvas_at_two(live_server, chromium):
    """At devicePixelRatio 3 the canvas is drawn at 2 device pixels per CSS pixel (the
    default picture's cells are still 4 or more pixels wide) and the frame asked for is sized
    to it: every column of the 240 shown, every row."""
    page = chromium.new_page(viewport={"width": 390, "height": 844}, device_scale_factor=3)
    problems = watch(page)
    page.goto(f"{live_server}/?acc=preview")
    page.wait_for_function(READY, timeout=40_000)
    page.wait_for_function("window.crackscope.view.drawnFrame", timeout=20_000)
    got = page.evaluate("""() => { const v = window.crackscope.view, r = v.canvas.getBoundingClientRect(), f = v.drawnFrame;
        return [v.canvas.width / r.width, v.canvas.height / r.height, f.sx, f.gy, v.lastGeom.kx * f.sx]; }""")
    assert got[0] == pytest.approx(2, abs=0.02) and got[1] == pytest.approx(2, abs=0.02), got
    assert got[2] == 1 and got[3] == 201 and got[4] >= 3, got
    page.close()
    assert not problems, problems
