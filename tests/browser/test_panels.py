"""Panels that tell the truth: a preset change or a reset clears every panel and read-out,
and Play/Pause shows the server's state (never flips back after a click)."""

from __future__ import annotations

import time

import pytest

from pagehelpers import open_page

pytestmark = [pytest.mark.browser, pytest.mark.timeout(150)]

SETUP = "L=40&eps0=0.2&view=window&acc=preview"
TIP_N = "document.getElementById('tip-plot').data[0].x.length"
PROFILE = "document.getElementById('profile-plot').data[0].name"


def run_until_panels_full(page):
    page.wait_for_function(f"{TIP_N} > 12 && {PROFILE} === 'just before a break'", timeout=30_000)
    return page.evaluate("window.crackscope.runs")


#: the x_tip trace starts again (no point of the old run: t rises from the new start) and
#: the tip opening is none yet or one that arrived after the new run started
FRESH = """() => {
    const c = window.crackscope, t = document.getElementById('tip-plot').data[0].x;
    const p = c.profile();
    const rising = t.every((v, i) => i === 0 || v >= t[i - 1]);
    return [rising, t.length === 0 || t[0] <= t[t.length - 1] / 2 + 1, p === null || p.run === c.runs];
}"""


def assert_cleared(page, runs_old, g_new):
    """Once the new run has started, nothing of the old run is left on any panel."""
    page.wait_for_function(f"window.crackscope.runs > {runs_old}", timeout=20_000)
    page.wait_for_function(f"{TIP_N} > 3", timeout=20_000)  # the new run fills them again
    page.wait_for_timeout(300)  # the next redraw of the plots
    assert page.evaluate(FRESH) == [True, True, True]
    now = page.evaluate("document.getElementById('vg-plot').data.find(t => (t.name || '').startsWith('now')).x")
    assert now == [] or now == [pytest.approx(g_new)]


def test_preset_change_and_reset_clear_every_panel(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?{SETUP}", 1280, 800)
    n_old = run_until_panels_full(page)
    page.select_option("#scene", "fast-sharp")
    assert_cleared(page, n_old, (0.345 / 0.35) ** 2)
    assert page.input_value("#eps0") == "0.345"
    page.wait_for_function("window.crackscope.started().params.eps0 === 0.345")
    assert "G/G0 = 0.9716" in page.text_content("#message")

    n_old = run_until_panels_full(page)
    page.click("#reset")
    assert_cleared(page, n_old, (0.345 / 0.35) ** 2)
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
