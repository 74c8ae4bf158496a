"""A teacher's review of the layout: presenter mode at 1280x800 and 1920x1080 keeps every
plot's area clear of its legend, tick labels and bound labels apart, read-outs and the
preset menu whole; the header does not re-wrap when its message grows."""

from __future__ import annotations

import pytest

from pagehelpers import open_page

pytestmark = [pytest.mark.browser, pytest.mark.timeout(150)]

#: boxes that must not overlap: y tick labels, the bound labels; things that must be whole
LAYOUT_JS = """() => {
  const boxes = (sel) => [...document.querySelectorAll(sel)].map((e) => e.getBoundingClientRect()).filter((r) => r.width);
  const overlaps = (rs) => rs.some((a, i) => rs.some((b, j) => j > i && a.left < b.right - 1 && b.left < a.right - 1
    && a.top < b.bottom - 1 && b.top < a.bottom - 1));
  const plotArea = (id) => document.querySelector(`#${id} .nsewdrag`).getBoundingClientRect();
  const inside = (r, a) => r.left < a.right && r.right > a.left && r.top < a.bottom && r.bottom > a.top;
  const sel = document.getElementById('scene');
  const ctx = document.createElement('canvas').getContext('2d');
  ctx.font = getComputedStyle(sel).font;
  const longest = Math.max(...[...sel.options].map((o) => ctx.measureText(o.textContent).width));
  return {
    yTicksOverlap: ['tip-plot', 'vg-plot', 'profile-plot'].filter((id) => overlaps(boxes(`#${id} .ytick text`))),
    boundLabelsOverlap: overlaps(boxes('#vg-plot .annotation')) && boxes('#vg-plot .annotation').map((r) => [r.left, r.right, r.top, r.bottom].map(Math.round)),
    legendsOverArea: ['vg-plot', 'profile-plot'].filter((id) => boxes(`#${id} .legend`).some((r) => inside(r, plotArea(id)))),
    keys: [...document.querySelectorAll('.plot-key')].map((k) => k.textContent),
    cutReadouts: [...document.querySelectorAll('.stats dd')].filter((d) => d.scrollWidth > d.clientWidth + 1).map((d) => d.id),
    menuRoom: sel.clientWidth - longest,
  };
}"""

#: a second lattice's point on the V-G plot: two lower bounds, two labels
TWO_BOUNDS_JS = """() => {
  const vg = window.crackscope.vgPlot;
  vg.upsert({ segment: 'job:layout:0', source: 'job', job: 'layout', jobName: 'L = 100 sweep', accuracy: 'preview',
    eps0: 0.2, G_over_G0: 0.3265, V: 0.5, V_err: 0.01, V_over_V0: 0.4, arrested: false,
    params: { E: 100, eta: 80, eps_c: 0.35, d: 1, L: 100, W: 800, a0: 200, eps0: 0.2 } });
  vg.draw();
}"""


@pytest.mark.parametrize("w,h", [(1280, 800), (1920, 1080)])
def test_presenter_mode_keeps_plots_readouts_and_menu_whole(live_server, chromium, artifacts, w, h):
    page, problems = open_page(chromium, f"{live_server}/?present=1&acc=preview", w, h)
    page.wait_for_function("document.getElementById('stat-window').textContent !== '–'", timeout=20_000)
    page.evaluate(TWO_BOUNDS_JS)
    page.wait_for_timeout(2600)  # every plot redrawn once
    got = page.evaluate(LAYOUT_JS)
    page.screenshot(path=str(artifacts / f"presenter-{w}x{h}.png"))
    assert not got["yTicksOverlap"] and not got["boundLabelsOverlap"], got
    assert not got["legendsOverArea"], got
    assert any("L = 100 sweep · L/d 100" in k and "now" in k for k in got["keys"]), got  # the job by its label
    assert not got["cutReadouts"] and got["menuRoom"] >= 0, got
    canvas_font = page.evaluate("window.crackscope.view.letterPx(13) / Math.min(devicePixelRatio, 2)")
    assert canvas_font >= 0.8 * page.evaluate(
        "parseFloat(getComputedStyle(document.getElementById('caption')).fontSize)")
    page.close()
    assert not problems, problems


def test_the_header_keeps_its_height_when_its_message_grows(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?L=40&eps0=0.1&acc=preview", 1280, 800)
    page.wait_for_function("!document.getElementById('eps0').disabled", timeout=20_000)
    short = page.evaluate("document.querySelector('header').getBoundingClientRect().height")
    # near the upper bound: the longest header line (measured in the same task: the run may
    # soon shatter this near eps_c)
    message, tall = page.evaluate("""() => {
        const box = document.getElementById('eps0-value');
        box.value = '0.3475'; box.dispatchEvent(new Event('change'));
        return [document.getElementById('message').textContent,
                document.querySelector('header').getBoundingClientRect().height];
    }""")
    assert "upper bound" in message and tall == short, (message, tall, short)
    page.close()
    assert not problems, problems
