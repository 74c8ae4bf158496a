"""The picture's colour map, as the page computes it: perceptually ordered for everyone.
Its CIE L* lightness rises steadily from relaxed to breaking bonds (also as a deuteranope
or protanope sees it, simulated with Machado et al.'s matrices), and equal strain steps are
steps of similar perceived size (CIE76 colour difference), so a class reads strain from
lightness alone and no part of the scale hangs on red against green."""

from __future__ import annotations

import pytest

from pagehelpers import open_page

pytestmark = [pytest.mark.browser, pytest.mark.timeout(150)]

STEPS = 32
#: Machado, Oliveira & Fernandes (2009), severity 1.0, on linear RGB
DEUTERANOPIA = ((0.367322, 0.860646, -0.227968), (0.280085, 0.672501, 0.047413),
                (-0.011820, 0.042940, 0.968881))
PROTANOPIA = ((0.152286, 1.052583, -0.204868), (0.114503, 0.786281, 0.099216),
              (-0.003882, -0.048116, 1.051998))


def linear(c: float) -> float:
    c /= 255
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def lab(rgb, matrix=None):
    r, g, b = (linear(v) for v in rgb)
    if matrix:
        r, g, b = (max(0.0, min(1.0, m[0] * r + m[1] * g + m[2] * b)) for m in matrix)
    xyz = (0.4124 * r + 0.3576 * g + 0.1805 * b, 0.2126 * r + 0.7152 * g + 0.0722 * b,
           0.0193 * r + 0.1192 * g + 0.9505 * b)
    f = [t ** (1 / 3) if t > 0.008856 else 7.787 * t + 16 / 116
         for t in (xyz[0] / 0.9505, xyz[1], xyz[2] / 1.089)]
    return 116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])


def test_the_strain_colour_map_is_ordered_in_lightness_for_every_viewer(live_server, chromium):
    page, problems = open_page(chromium, f"{live_server}/?acc=preview", 1280, 800)
    colours = page.evaluate(f"""async () => {{ const m = await import('/src/render/colormap.js');
      return Array.from({{ length: {STEPS + 1} }}, (_, i) => m.strainColor(i / {STEPS})); }}""")
    for matrix in (None, DEUTERANOPIA, PROTANOPIA):
        L = [lab(c, matrix)[0] for c in colours]
        assert all(b > a for a, b in zip(L, L[1:])), (matrix, L)
    labs = [lab(c) for c in colours]
    steps = [sum((p - q) ** 2 for p, q in zip(a, b)) ** 0.5 for a, b in zip(labs, labs[1:])]
    assert max(steps) < 2.5 * min(steps), steps
    page.close()
    assert not problems, problems


#: the text of the page a class reads, with the colour it is drawn in and the colour behind it
TEXT_COLOURS_JS = """() => {
  const rgb = (s) => (s.match(/[\\d.]+/g) || []).map(Number);
  const behind = (e) => { for (; e; e = e.parentElement) { const c = rgb(getComputedStyle(e).backgroundColor);
    if (c.length === 3 || c[3] > 0) return c.slice(0, 3); } return [255, 255, 255]; };
  const out = [];
  for (const sel of ['#message', '#caption', '.stats dt', '.stats dd', '#controls label', '.note', '.defs', '.plot-box figcaption', '.legend'])
    for (const e of document.querySelectorAll(sel)) if (e.offsetParent !== null && e.textContent.trim())
      out.push([sel, rgb(getComputedStyle(e).color).slice(0, 3), behind(e)]);
  return out;
}"""


def luminance(rgb) -> float:
    r, g, b = (linear(v) for v in rgb)
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def contrast(a, b) -> float:
    hi, lo = sorted((luminance(a), luminance(b)), reverse=True)
    return (hi + 0.05) / (lo + 0.05)


def test_the_high_contrast_theme_gives_every_text_a_contrast_of_seven(live_server, chromium, artifacts):
    """WCAG's enhanced contrast (7:1) for every text a class reads, which the default theme's
    muted greys do not all reach; the choice stays for the next page of this browser."""
    page, problems = open_page(chromium, f"{live_server}/?acc=preview", 1920, 1080)
    low = [(s, round(contrast(c, b), 1)) for s, c, b in page.evaluate(TEXT_COLOURS_JS) if contrast(c, b) < 7]
    assert low  # the default theme's muted type: the check below can fail
    page.click("#contrast")
    assert page.get_attribute("#contrast", "aria-pressed") == "true"
    low = [(s, round(contrast(c, b), 1)) for s, c, b in page.evaluate(TEXT_COLOURS_JS) if contrast(c, b) < 7]
    page.screenshot(path=str(artifacts / "high-contrast-1920x1080.png"))
    assert not low, low
    page.reload()
    page.wait_for_function("document.documentElement.classList.contains('contrast')", timeout=30_000)
    page.click("#contrast")  # and off again, for the pages after this test
    page.close()
    assert not problems, problems
