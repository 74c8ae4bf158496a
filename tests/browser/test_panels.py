"""Panels that tell the truth: a preset change or a reset clears every panel and read-out,
and Play/Pause shows the server's state (never flips back after a click)."""

from __future__ import annotations

import time

import pytest

from pagehelpers import open_page

pytestmark = [pytest.mark.browser, pytest.mark.timeout(150)]

SETUP = "L=40&eps0=0.2&view=window&acc=preview"
TIP_T = "Math.max(0, ...document.getElementById('tip-plot').data[0].x)"
PROFILE = "document.getElementById('profile-plot').data[0].name"


def run_until_panels_full(page):
    page.wait_for_function(f"{TIP_T} > 20 && {PROFILE} === 'just before a break'", timeout=30_000)
    return page.evaluate(TIP_T)


def assert_cleared(page, t_old, g_new):
    """Within a moment, nothing of the old run is left on any panel."""
    page.wait_for_function(
        f"{TIP_T} < {t_old / 2} && {PROFILE} === 'waiting for a break'", timeout=5_000, polling=20)
    now = page.evaluate("document.getElementById('vg-plot').data.find(t => t.name.startsWith('now')).x")
    assert now == [] or now == [pytest.approx(g_new)]


def test_preset_change_and_reset_clear_every_panel(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?{SETUP}", 1280, 800)
    t_old = run_until_panels_full(page)
    page.select_option("#scene", "fast-sharp")
    assert_cleared(page, t_old, (0.345 / 0.35) ** 2)
    assert page.input_value("#eps0") == "0.345"
    page.wait_for_function("window.crackscope.started().params.eps0 === 0.345")
    assert "G/G0 = 0.9716" in page.text_content("#message")

    t_old = run_until_panels_full(page)
    page.click("#reset")
    assert_cleared(page, t_old, (0.345 / 0.35) ** 2)
    page.wait_for_function(f"{TIP_T} > 0", timeout=20_000)  # and the new run fills them again
    page.close()
    assert not problems, problems


def test_play_pause_shows_the_true_state(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?{SETUP}", 1280, 800)
    page.wait_for_function("document.getElementById('stat-state').textContent === 'running'"
                           " && !document.getElementById('play').disabled", timeout=20_000)
    page.evaluate("""() => {
        const b = document.getElementById('play');
        window.labels = [];
        new MutationObserver(() => window.labels.push(b.textContent + (b.disabled ? ' (disabled)' : '')))
            .observe(b, { childList: true, characterData: true, subtree: true, attributes: true });
    }""")
    for want, label in (("paused", "Play"), ("running", "Pause"), ("paused", "Play")):
        page.evaluate("window.labels.length = 0")
        page.click("#play")
        page.wait_for_function(f"window.crackscope.play.state === '{want}' && !window.crackscope.play.pending",
                               timeout=10_000)
        time.sleep(0.8)  # stats keep arriving: the button must not flip back
        labels = page.evaluate("window.labels")
        assert page.text_content("#play") == label, labels
        shown = [x for x in labels if not x.endswith("(disabled)")]
        assert set(shown) <= {label}, labels  # enabled only once confirmed, then steady
        assert page.text_content("#stat-state") == want
    page.close()
    assert not problems, problems
