"""A teacher's review of presenter mode: at a laptop's and a projector's size everything a
class must see (header sentence, picture, colour key, read-outs, definitions, the three
plots and their keys) fits the screen, the picture keeps its aspect, and the read-outs say
which columns are drawn and how wide the window is."""

from __future__ import annotations

import pytest

from pagehelpers import open_page

pytestmark = [pytest.mark.browser, pytest.mark.timeout(150)]

#: what a class must see, with its box; the header's sentence whole; the drawn cells' aspect
SEEN_JS = """() => {
  const box = (e) => { const r = e.getBoundingClientRect(); return [Math.round(r.left), Math.round(r.top), Math.round(r.right), Math.round(r.bottom)]; };
  const seen = {};
  for (const sel of ['header', '#caption', '#network', '.legend', '.stats', '#defs', '#tip-plot', '#vg-plot', '#profile-plot'])
    seen[sel] = box(document.querySelector(sel));
  document.querySelectorAll('.plot-key').forEach((k, i) => { seen[`key ${i}: ${k.textContent}`] = box(k); });
  const msg = document.getElementById('message');
  const v = window.crackscope.view, g = v.lastGeom, f = v.drawnFrame;
  return {
    seen, message: msg.textContent, messageCut: msg.scrollHeight > msg.clientHeight + 1 || msg.scrollWidth > msg.clientWidth + 1,
    aspect: g.kx / (g.ky * window.crackscope.started().params.d * (1 + g.X * f.eps0)),
    cols: g.cols, windowCols: window.crackscope.started().derived.window_columns,
    frame: [f.sx, f.gy, f.n], canvas: document.getElementById('network').clientWidth,
    box: document.getElementById('network').parentElement.clientWidth,
    drawn: document.getElementById('stat-window').textContent,
    label: document.querySelector('#stat-window').previousElementSibling.textContent,
  };
}"""


@pytest.mark.parametrize("w,h", [(1280, 800), (1920, 1080)])
def test_presenter_mode_fits_the_screen_and_keeps_the_pictures_aspect(live_server, chromium, artifacts, w, h):
    page, problems = open_page(chromium, f"{live_server}/?present=1&acc=preview", w, h)  # L = 200
    page.wait_for_function("document.querySelector('#vg-plot + figcaption .plot-key')"
                           " && document.querySelector('#profile-plot + figcaption .plot-key')", timeout=60_000)
    page.wait_for_timeout(2600)  # every plot redrawn once at its size
    got = page.evaluate(SEEN_JS)
    page.screenshot(path=str(artifacts / f"presenter-fit-{w}x{h}.png"))
    off = {k: b for k, b in got["seen"].items() if b[0] < 0 or b[1] < 0 or b[2] > w or b[3] > h}
    assert not off, (off, got["seen"])
    assert len([k for k in got["seen"] if k.startswith("key")]) == 2, got["seen"]  # V-G and tip-opening keys
    assert not got["messageCut"] and "G/G0" in got["message"], got
    # a cell drawn as wide as it is tall (the strip's strain, times the exaggeration, included)
    assert 0.85 <= got["aspect"] <= 1.18, got
    # the read-out names what is drawn: the canvas's columns of the window's
    assert got["label"] == "columns drawn"
    drawn, wc = round(got["cols"]), got["windowCols"]
    sx, gy, n = got["frame"]
    assert got["drawn"] == (f"{min(drawn, wc)} of {wc}" if drawn < wc + sx else f"{wc} + {drawn - wc}"), got
    # as fine as the canvas allows (every column and row of the strip), filling its box
    assert sx == 1 and gy == n + 1, got
    assert got["canvas"] >= got["box"] - 2, got
    page.close()
    assert not problems, problems


def test_the_drawn_columns_read_out_follows_the_view(live_server, chromium):
    """Outside presenter mode the lab view draws the 240 columns asked for of a 501-column
    window; the whole-window view draws them all."""
    page, problems = open_page(chromium, f"{live_server}/?acc=preview&span=240", 1280, 800)
    page.wait_for_function("document.getElementById('stat-window').textContent !== '–'", timeout=30_000)
    assert page.text_content("#stat-window") == "240 of 501"
    page.check("input[name=view][value=window]")
    page.wait_for_function("document.getElementById('stat-window').textContent === '501 of 501'", timeout=10_000)
    page.close()
    assert not problems, problems


def test_a_presenters_png_keeps_every_line_whole(live_server, chromium, artifacts):
    """Presenter mode's picture is narrower than its read-out lines: the PNG widens to them
    (its right edge stays white under the picture, no line runs into it)."""
    from PIL import Image

    page, problems = open_page(chromium, f"{live_server}/?present=1&acc=preview", 1280, 800)
    page.wait_for_function("window.crackscope.lastStats()", timeout=30_000)
    with page.expect_download() as dl:
        page.click("#export-png")
    png = Image.open(dl.value.path()).convert("RGB")
    png.save(artifacts / "presenter-export-1280x800.png")
    ch = page.evaluate("document.getElementById('network').height")
    w, h = png.size
    edge = [png.getpixel((x, y)) for x in range(w - 4, w) for y in range(ch, h)]
    assert all(min(rgb) > 240 for rgb in edge), "a line runs into the PNG's right edge"
    page.close()
    assert not problems, problems
