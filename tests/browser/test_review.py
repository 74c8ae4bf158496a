"""A teacher's review, item by item: read-outs follow the slider at once, a preset's eps0 is
shown rounded, tick labels are plain numbers."""

from __future__ import annotations

import re

import pytest

from pagehelpers import open_page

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
