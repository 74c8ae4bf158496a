"""Layout at a projector's, a laptop's and a phone's size, in normal and presenter mode:
nothing cut off, plots sized to the screen, large plot type; the tip region zooms until
beads and bonds show, with the tip's bond visible."""

from __future__ import annotations

import pytest

from pagehelpers import CUT_OFF_JS, OVERLAP_JS, open_page

pytestmark = [pytest.mark.browser, pytest.mark.timeout(180)]

SIZES = [(1920, 1080), (1280, 800), (390, 844)]
TICK_PX = "parseFloat(getComputedStyle(document.querySelector('#vg-plot .xtick text')).fontSize)"
SETTLED = ("document.querySelector('#vg-plot .xtick text') && document.querySelector('#tip-plot .xtick text')"
           " && document.querySelector('#profile-plot .xtick text')")


#: every control of the jobs panel, scrolled into view, is the topmost element at its centre
#: (the sticky controls column must not cover it)
UNCOVERED_JS = """() => {
  const out = [];
  for (const el of document.querySelectorAll('#jobs-panel button, #jobs-panel input, #jobs-panel select')) {
    el.scrollIntoView({ block: 'center' });
    const r = el.getBoundingClientRect();
    const top = document.elementFromPoint(r.left + r.width / 2, r.top + r.height / 2);
    if (top !== el && !el.contains(top)) out.push(`${el.id || el.textContent}: covered by ${top && (top.id || top.tagName)}`);
  }
  window.scrollTo(0, 0);
  return out;
}"""


def settle(page):
    page.wait_for_function(SETTLED, timeout=20_000)
    page.wait_for_timeout(1200)  # the next redraw of every plot (each at most once a second)


def test_nothing_cut_off_at_three_sizes_and_presenter_mode_is_large(live_server, chromium, artifacts):
    page, problems = open_page(chromium, f"{live_server}/?L=40&eps0=0.2&acc=preview", *SIZES[0])
    page.wait_for_function("window.crackscope.points().length > 0", timeout=40_000)
    for w, h in SIZES:
        page.set_viewport_size({"width": w, "height": h})
        for presenter in (False, True):
            if page.evaluate("document.body.classList.contains('presenter')") != presenter:
                page.click("#presenter")
            settle(page)
            where = f"{w}x{h}{' presenter' if presenter else ''}"
            page.screenshot(path=str(artifacts / f"layout-{w}x{h}{'-presenter' if presenter else ''}.png"))
            assert page.evaluate(CUT_OFF_JS) == [], where
            assert page.evaluate(OVERLAP_JS) == [], where
            assert page.evaluate(UNCOVERED_JS) == [], where
            if not presenter:
                normal_tick = page.evaluate(TICK_PX)
                continue
            tick = page.evaluate(TICK_PX)
            page_text = page.evaluate("parseFloat(getComputedStyle(document.getElementById('caption')).fontSize)")
            assert tick >= 1.15 * normal_tick and tick >= 0.75 * page_text, (where, tick, normal_tick, page_text)
            # each plot fits on the screen, and on a wide screen sits beside the others
            boxes = page.evaluate("""['tip-plot', 'vg-plot', 'profile-plot'].map(id => {
                const r = document.getElementById(id).getBoundingClientRect(); return [r.width, r.height, r.bottom]; })""")
            for bw, bh, _ in boxes:
                assert bh <= h and bh >= 0.3 * h, (where, boxes)
            if w >= 1280:  # a projector's screen holds the canvas, read-outs and plots at once
                assert all(bottom <= h for _, _, bottom in boxes), (where, boxes)
                for sel in ("#play", "#eps0", "#share", "#export-png"):
                    box = page.locator(sel).bounding_box()
                    assert box and box["y"] + box["height"] <= h, (where, sel, box)
            if w >= 1800:  # three side by side, beside the controls column
                assert all(bw > 0.24 * w for bw, _, _ in boxes), boxes
        page.click("#presenter")  # back to normal for the next size
    page.close()
    assert not problems, problems


def test_zoom_shows_beads_and_bonds_at_the_papers_size(live_server, chromium, artifacts):
    page, problems = open_page(chromium, f"{live_server}/?zoom=8", 1920, 1080)  # L = 200
    page.wait_for_function("window.crackscope.view.bondMode && window.crackscope.view.drawnFrame.tip > 402",
                           timeout=30_000)
    page.locator("#network").screenshot(path=str(artifacts / "zoom-tip-L200.png"))
    # the tip's bond (crack layer, first intact column) is not hidden under the tip marker:
    # the canvas shows its strain colour, which near the running tip is yellow to red
    colours = []
    for _ in range(6):
        colours.append(page.evaluate("""() => {
            const v = window.crackscope.view, f = v.drawnFrame, g = v.lastGeom;
            const c = f.tip - f.x0, r = f.rows.indexOf(f.m);
            const x = g.px(f.tip + 0.5), y = (g.py(f.m, f.u[c * f.gy + r]) + g.py(f.m + 1, f.u[c * f.gy + r + 1])) / 2;
            return Array.from(v.ctx.getImageData(Math.round(x), Math.round(y), 1, 1).data.slice(0, 3));
        }"""))
        page.wait_for_timeout(100)
    assert not any(all(ch > 200 for ch in rgb) for rgb in colours), colours  # never the white marker
    assert max(rgb[0] for rgb in colours) > 150, colours  # a bond near threshold
    page.close()
    problems = [p for p in problems if "willReadFrequently" not in p]  # this test's own readbacks
    assert not problems, problems
