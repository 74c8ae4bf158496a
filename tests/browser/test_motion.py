"""A first visit: the crack starts by itself, the page says what is on the screen, and in
the default view the running crack is seen to move (changed pixels between two shots)."""

from __future__ import annotations

import pytest

from pagehelpers import open_page

pytestmark = [pytest.mark.browser, pytest.mark.timeout(150)]


def test_first_visit_runs_a_crack_you_can_see_move(live_server, chromium, artifacts):
    page, problems = open_page(chromium, f"{live_server}/", 1920, 1080)  # the paper's L = 200
    # no click needed: it runs, and one line says what the canvas shows
    page.wait_for_function("document.getElementById('stat-state').textContent === 'running'",
                           timeout=20_000)
    assert page.is_checked("input[name=view][value=lab]")
    caption = page.text_content("#caption")
    assert "crack" in caption and "still" in caption and "bond strain / εc" in caption
    defs = page.text_content("#defs")
    for term in ("G = ½Eε0²L", "G0 = ½Eεc²L", "V0 = d/τ = dE/η", "2.4 d/L", "G/G0 = 1"):
        assert term in defs, term
    # on the still lattice the tip crosses the screen: two shots without a jump between
    # them show the crack advanced (the lattice's own marks stay where they were)
    page.wait_for_function("window.crackscope.view.frame && window.crackscope.view.frame.tip > 420",
                           timeout=30_000)
    # canvas snapshots taken in the page with the view's state, in one task each
    snap = """(keep) => {
        const v = window.crackscope.view, c = v.canvas;
        const img = v.ctx.getImageData(0, 0, c.width, c.height);
        const s = { c0: v.lastGeom.c0, tip: v.drawnFrame.tip, jumps: v.jumps,
                    pxPerCol: c.getBoundingClientRect().width / v.lastGeom.cols };
        if (keep) { window.snapA = img; return s; }
        const a = window.snapA.data, b = img.data;
        let n = 0;
        for (let i = 0; i < a.length; i += 4) {
            if (Math.max(Math.abs(a[i] - b[i]), Math.abs(a[i + 1] - b[i + 1]), Math.abs(a[i + 2] - b[i + 2])) > 24) n++;
        }
        return { ...s, changed: n / (a.length / 4) };
    }"""
    # the second shot once the drawn tip has moved 120 px on screen (however slowly a
    # loaded machine steps it), or the stretch jumped meanwhile (then again from there)
    moved_on = """([jumps, tip, pxPerCol]) => {
        const v = window.crackscope.view;
        return v.jumps !== jumps || (v.drawnFrame.tip - tip) * pxPerCol > 120;
    }"""
    for attempt in range(30):
        first = page.evaluate(snap, True)
        page.wait_for_function(moved_on, arg=[first["jumps"], first["tip"], first["pxPerCol"]],
                               timeout=30_000, polling="raf")
        second = page.evaluate(snap, False)
        if first["jumps"] == second["jumps"] and (second["tip"] - first["tip"]) * first["pxPerCol"] > 60:
            break
    else:
        pytest.fail("no interval without a re-centring while the tip moved")
    assert first["c0"] == second["c0"]
    tip_a, tip_b, c0_a, changed = first["tip"], second["tip"], first["c0"], second["changed"]
    px_per_col = first["pxPerCol"]
    page.locator("#network").screenshot(path=str(artifacts / "motion-lab.png"))
    moved_px = (tip_b - tip_a) * px_per_col
    print(f"lab view: tip {tip_a} -> {tip_b} over still columns from {c0_a}: moved {moved_px:.0f} px "
          f"on screen, {100 * changed:.2f} % of canvas pixels changed")
    assert moved_px > 60  # the tip itself crosses the screen
    assert changed > 0.003, changed  # following the tip, a shot 1 s later changed < 0.01 %
    # the still stretch is re-centred in visible jumps as the tip runs on
    page.wait_for_function("window.crackscope.view.jumps >= 1", timeout=30_000)

    # following the tip, the numbered material columns stream past: from a drawn frame of
    # the tip view (its columns moved with the tip since the frame before) until the tip
    # has run on as far as it crossed the lab view above (however slowly a loaded
    # machine steps it)
    page.check("input[name=view][value=tip]")
    page.wait_for_function("""() => {
        const v = window.crackscope.view, f = v.drawnFrame, was = window.tipViewSeen;
        window.tipViewSeen = { seq: f.seq, tip: f.tip, lead: f.tip - f.x0 };
        return v.mode === 'tip' && was && f.seq !== was.seq && f.tip !== was.tip
            && Math.abs(f.tip - f.x0 - was.lead) <= f.sx;
    }""", timeout=30_000, polling="raf")
    before = page.evaluate(snap, True)
    page.wait_for_function(f"window.crackscope.view.drawnFrame.tip >= {before['tip']} + "
                           f"60 / {before['pxPerCol']}", timeout=30_000)
    after = page.evaluate(snap, False)
    changed_tip = after["changed"]
    print(f"tip view: {100 * changed_tip:.2f} % changed while the tip ran "
          f"{after['tip'] - before['tip']} columns")
    assert changed_tip > 0.002, changed_tip
    page.close()
    problems = [p for p in problems if "willReadFrequently" not in p]  # this test's own readbacks
    assert not problems, problems
