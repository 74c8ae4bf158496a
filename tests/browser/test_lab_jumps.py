"""The still-lattice (lab) view at the paper's L = 200: measured as a class sees it, by
canvas screenshots 0.25 s apart and the x of the tip marker (its white carets) in each, the
tip crosses most of the screen between the view's jumps, and each jump moves the still
stretch by 0.9 of its width (also where the stretch reaches past the simulated window)."""

from __future__ import annotations

import io
import time

import numpy as np
import pytest
from PIL import Image

from pagehelpers import open_page

pytestmark = [pytest.mark.browser, pytest.mark.timeout(150)]

STATE_JS = "(() => { const g = window.crackscope.view.lastGeom; return [g.c0, g.cols]; })()"


def marker_x(png: bytes) -> float | None:
    """The mean x of the tip marker's pure white pixels (nothing else on the canvas is)."""
    a = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))
    xs = np.nonzero((a == 255).all(axis=2))[1]
    return float(xs.mean()) if len(xs) else None


#: the view's jumps this far apart (wall s) leave several screenshots between two of them
JUMP_PERIOD_S = 3.0


def slow_to_jumps_apart(page, period_s: float) -> None:
    """Where the machine runs the crack so fast that the view jumps more often than every
    ``period_s``, turn the page's speed down (its Speed slider) until it does not: the shots
    then resolve the stretch between two jumps on any machine."""
    starts, t0 = [], time.monotonic()
    while len(starts) < 3 and time.monotonic() - t0 < 3 * period_s:
        c0 = page.evaluate(STATE_JS)[0]
        if not starts or starts[-1][1] != c0:
            starts.append((time.monotonic(), c0))
        page.wait_for_timeout(20)
    if len(starts) < 3:
        return  # slower than that already
    period = (starts[-1][0] - starts[1][0]) / (len(starts) - 2)
    factor = max(0.02, min(1.0, round(period / period_s / 0.02) * 0.02))
    page.evaluate("f => { const s = document.getElementById('speed'); s.value = f; "
                  "s.dispatchEvent(new Event('input', {bubbles: true})); "
                  "s.dispatchEvent(new Event('change', {bubbles: true})); }", factor)


@pytest.mark.parametrize("query,w,h", [("acc=preview", 1920, 1080), ("acc=preview&present=1", 1280, 800)])
def test_the_tip_crosses_the_still_lattice_between_rare_jumps(live_server, chromium, artifacts, query, w, h):
    page, problems = open_page(chromium, f"{live_server}/?{query}", w, h)
    page.wait_for_function("window.crackscope.view.lastGeom && window.crackscope.view.frame.tip > 450",
                           timeout=40_000)
    slow_to_jumps_apart(page, JUMP_PERIOD_S)
    canvas = page.locator("#network")
    shots = []  # (marker x as a fraction of the canvas's width, stretch start, its columns)
    t0, unsure = time.monotonic(), 0  # shots during which the view jumped: which stretch they show is unknown
    for i in range(80):
        before = page.evaluate(STATE_JS)
        png = canvas.screenshot()
        if page.evaluate(STATE_JS) != before:
            unsure += 1
            continue
        x, (c0, cols) = marker_x(png), before
        image = Image.open(io.BytesIO(png))
        if i < 4:
            image.save(artifacts / f"lab-jumps-{w}x{h}-{i}.png")
        shots.append((None if x is None else x / image.size[0], c0, cols))
        if len({c for _, c, _ in shots}) >= 4 and len(shots) >= 12:
            break
        page.wait_for_timeout(250)
    elapsed = time.monotonic() - t0
    page.close()
    seen = [s for s in shots if s[0] is not None]
    assert len(seen) >= 0.9 * len(shots) and unsure <= 0.3 * (len(shots) + unsure), (unsure, shots)
    starts = sorted({c0 for _, c0, _ in seen})
    assert len(starts) >= 2, f"no jump in {elapsed:.1f} s: {shots}"
    cols = seen[-1][2]
    # each jump moves the stretch by 0.9 of its width (LAB_LEFT 0.05 to LAB_RIGHT 0.95)
    for a, b in zip(starts, starts[1:]):
        assert b - a >= 0.85 * cols, (starts, cols)
    # between jumps the marker moves only forward, and on the still stretches it is seen
    # from one side of the screen to the other
    by_stretch = {}
    for x, c0, _ in seen:
        by_stretch.setdefault(c0, []).append(x)
    shown = [(c, [round(x, 3) for x in xs]) for c, xs in by_stretch.items()]
    for xs in by_stretch.values():
        assert all(b >= a - 0.01 for a, b in zip(xs, xs[1:])), shown
        assert 0.02 <= min(xs) and max(xs) <= 0.98, shown
    # the marker enters a stretch near its left (LAB_LEFT) and leaves it near its right
    # (LAB_RIGHT), seen to within what the shots resolve: the longest move between two
    # shots of one stretch (shots come further apart, the tip moving further, under load)
    xs = [x for x, _, _ in seen]
    step = max((b - a for v in by_stretch.values() for a, b in zip(v, v[1:])), default=0.0)
    assert min(xs) <= max(0.3, 0.05 + step + 0.05), (step, shown)
    assert max(xs) >= min(0.7, 0.95 - step - 0.05), (step, shown)
    print(f"{query} at {w}x{h}: {len(starts) - 1} jumps in {elapsed:.1f} s ({len(shots)} shots), "
          f"{cols} columns, stretch starts {starts}, longest move between shots {step:.3f}; "
          f"marker x / width by stretch: {shown}")
    assert not problems, problems
