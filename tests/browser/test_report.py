"""The reproduction's report (index.html) as a researcher reads it, in Chromium.

For every plotly figure, each axis that plotly laid out (``_fullLayout``) spans its data
within a decade on either side (log axes), every reference line lies inside it, a series
has one legend entry, no two labels overlap, and the PNG of the same figure (its axes as
matplotlib drew them, ``<id>.axes.json``) shows the same ranges.  The first screen says
what was run (plan, code, cores, wall time, how to rerun).  Screenshots of every figure at each size are kept in artifacts/.

The old report failed this on the figures it drew unreadably: vertical and horizontal lines
given as log10 on log axes (plotly's shapes take data values there; it clipped the negative
ones to 10^-67.5 and 10^-48.5 and autoranged down to them).

The report is the toy plan's, made once per session (tests/reporthelpers.py); set
CRACKSCOPE_REPORT to a report folder (the quick or the full one) to check that instead.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest

from reporthelpers import tiny_report

pytestmark = pytest.mark.browser

SIZES = [(1400, 1000), (1920, 1080)]
#: how far (decades on a log axis, data spans on a linear one) a range may reach past its data
LOG_SLACK, LINEAR_SLACK = 1.0, 0.5

FIGURES_JS = """() => [...document.querySelectorAll('.js-plotly-plot')].map((gd) => {
  const L = gd._fullLayout, axes = {};
  for (const k of Object.keys(L))
    if (/^[xy]axis\\d*$/.test(k)) axes[k] = {type: L[k].type, range: L[k].range.slice()};
  const traces = gd._fullData.filter((t) => t.visible !== false).map((t) => ({
    x: Array.from(t.x || []), y: Array.from(t.y || []), xaxis: t.xaxis, yaxis: t.yaxis}));
  const shapes = (L.shapes || []).map((s) => ({xref: s.xref, yref: s.yref, x0: s.x0, y0: s.y0}));
  const legend = [...gd.querySelectorAll('.legend .legendtext')].map((t) => t.textContent);
  const bar = gd.querySelector('.legend .scrollbar');
  const scrolls = !!bar && bar.getBoundingClientRect().height > 0;
  return {id: gd.id, axes, traces, shapes, legend, scrolls};
})"""

#: pairs of labels of one figure (ticks, axis and panel titles, legend) whose boxes overlap
#: or stand closer than 3 px side by side (two titles that read as one line)
OVERLAPS_JS = """(id) => {
  const gd = document.getElementById(id), out = [];
  const sel = '.xtick text, .ytick text, .g-xtitle text, .g-ytitle text, .annotation-text, .legendtext, .gtitle';
  const boxes = [...gd.querySelectorAll(sel)].map((t) => [t.textContent, t.getBoundingClientRect()])
    .filter(([s, r]) => s && r.width > 0);
  for (let i = 0; i < boxes.length; i++) for (let j = i + 1; j < boxes.length; j++) {
    const [a, ra] = boxes[i], [b, rb] = boxes[j];
    const w = Math.min(ra.right, rb.right) - Math.max(ra.left, rb.left);
    const h = Math.min(ra.bottom, rb.bottom) - Math.max(ra.top, rb.top);
    const sideBySide = h > 0.5 * Math.min(ra.height, rb.height) && w > -3;
    if ((w > 1 && h > 1) || sideBySide) out.push(`'${a}' overlaps '${b}'`);
  }
  return out;
}"""


@pytest.fixture(scope="module")
def report() -> Path:
    given = os.environ.get("CRACKSCOPE_REPORT")
    return Path(given) if given else tiny_report()[0]


def _coord(axis: dict, v: float) -> float | None:
    """A data value in the axis's own coordinate (log10 on a log axis); None: not drawable."""
    if v is None or not math.isfinite(v):
        return None
    if axis["type"] == "log":
        return math.log10(v) if v > 0 else None
    return v


def _values(fig: dict) -> tuple[dict, dict]:
    """Every drawable value of the traces, and of the reference lines (shapes), by the
    axis it is drawn on (xaxis, yaxis2, …), in the axis's coordinate."""
    data: dict[str, list[float]] = {}
    refs: dict[str, list[float]] = {}
    for t in fig["traces"]:
        for w in "xy":
            name = w + "axis" + t[w + "axis"][1:]
            axis = fig["axes"][name]
            data.setdefault(name, []).extend(c for v in t[w] if (c := _coord(axis, v)) is not None)
    for s in fig["shapes"]:
        for w in "xy":
            if "domain" not in s[w + "ref"] and s[w + "ref"] != "paper":
                name = w + "axis" + s[w + "ref"][1:]
                refs.setdefault(name, []).append(_coord(fig["axes"][name], s[w + "0"]))
    return data, refs


def axis_problems(fig: dict) -> list[str]:
    """What is wrong with a figure's axes, given its plotly layout, data and shapes: a range
    that cuts the data or a reference line, or reaches more than a decade (half the data's
    span, linear) past them; a reference line that is not drawable or lies more than two
    decades (one span) from the data; a legend entry listed twice."""
    problems = []
    data, refs = _values(fig)
    for name in sorted(set(data) | set(refs)):
        axis, values, lines = fig["axes"][name], data.get(name, []), refs.get(name, [])
        lo, hi = axis["range"]
        log = axis["type"] == "log"
        if not values:
            continue
        d_lo, d_hi = min(values), max(values)
        # one value (a single strip in a small plan) has no span: its own size is the scale
        span = d_hi - d_lo if d_hi > d_lo else max(abs(d_hi), 1e-12)
        for c in lines:
            if c is None or c < d_lo - (2 if log else span) or c > d_hi + (2 if log else span):
                problems.append(f"{name}: a reference line at {c} is far from the data "
                                f"{d_lo:.3g}..{d_hi:.3g} ({axis['type']})")
        shown = values + [c for c in lines if c is not None]
        s_lo, s_hi = min(shown), max(shown)
        slack = LOG_SLACK if log else LINEAR_SLACK * span
        if lo > s_lo + 1e-9 or hi < s_hi - 1e-9:
            problems.append(f"{name} range {lo:.3g}..{hi:.3g} cuts its content {s_lo:.3g}..{s_hi:.3g}")
        if s_lo - lo > slack or hi - s_hi > slack:
            problems.append(f"{name} range {lo:.3g}..{hi:.3g} runs far past its data "
                            f"{d_lo:.3g}..{d_hi:.3g} ({axis['type']})")
    repeated = sorted({n for n in fig["legend"] if fig["legend"].count(n) > 1})
    if repeated:
        problems.append(f"legend lists {repeated} more than once")
    if fig.get("scrolls"):
        problems.append("the legend does not fit: it scrolls")
    return problems


def png_mismatches(fig: dict, report: Path) -> list[str]:
    """Where the PNG's drawn axes (``<id>.axes.json``) differ from the page's ranges."""
    fid = fig["id"].removeprefix("fig-")
    drawn_path = report / f"{fid}.axes.json"
    if not drawn_path.exists():
        return [f"{fig['id']}: no {drawn_path.name} beside its PNG"]
    out = []
    for k, panel in enumerate(json.loads(drawn_path.read_text())):
        for w in "xy":
            name = f"{w}axis{k + 1 if k else ''}"
            axis = fig["axes"][name]
            lim = [math.log10(v) if panel[w]["scale"] == "log" else v for v in panel[w]["lim"]]
            span = abs(axis["range"][1] - axis["range"][0])
            if (panel[w]["scale"] == "log") != (axis["type"] == "log") or any(
                    abs(a - b) > 0.01 * span for a, b in zip(lim, axis["range"])):
                out.append(f"{fid} panel {k} {w}: page {axis['range']} ({axis['type']}), "
                           f"PNG {lim} ({panel[w]['scale']})")
    return out


def _open(chromium, report: Path, size):
    page = chromium.new_page(viewport={"width": size[0], "height": size[1]})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto((report / "index.html").resolve().as_uri(), timeout=180_000)
    page.wait_for_function("document.querySelectorAll('.js-plotly-plot').length > 0 && "
                           "[...document.querySelectorAll('.js-plotly-plot')]"
                           ".every((gd) => gd._fullLayout && gd._fullLayout._size)",
                           timeout=180_000)
    return page, errors


def first_screen_problems(page, meta: dict, height: int) -> list[str]:
    """The run's table (#run) in the first screen, saying what the run's numbers say."""
    box = page.locator("#run").bounding_box() if page.locator("#run").count() else None
    if not box or box["y"] + box["height"] > height:
        return [f"the run's table is not on the first screen: {box}"]
    text = page.locator("#run").inner_text()
    wanted = [*("What was run", "Code", "Machine", "Wall time", "Computed", "Rerun"),
              f"{meta['wall_s']:.1f} s from the command's start", meta["command"],
              meta["code_version"], f"{meta['cores']} cores", meta["plan_summary"]]
    return [f"the first screen lacks {w!r}" for w in wanted if w not in text]


def size_problems(page, report: Path, meta: dict, artifacts: Path, size) -> list[str]:
    """Every check of the page at one window size; its screenshots into artifacts/."""
    tag = f"report-{meta['plan']}-{size[0]}x{size[1]}"
    page.screenshot(path=str(artifacts / f"{tag}-first-screen.png"))
    problems = first_screen_problems(page, meta, size[1])
    figures = page.evaluate(FIGURES_JS)
    if len(figures) < (1 if meta.get("only") else 8):
        problems.append(f"only {len(figures)} plotly figures")
    for fig in figures:
        shot = artifacts / f"{tag}-{fig['id'].removeprefix('fig-')}.png"
        page.locator(f'[id="{fig["id"]}"]').screenshot(path=str(shot))
        problems += [f"{fig['id']}: {p}" for p in axis_problems(fig)]
        problems += [f"{fig['id']} at {size}: {p}" for p in page.evaluate(OVERLAPS_JS, fig["id"])]
        problems += png_mismatches(fig, report)
    return problems


def test_every_figure_of_the_report_reads_in_chromium(chromium, report, artifacts):
    """At 1400x1000, then (the same page, resized) 1920x1080."""
    meta = json.loads((report / "numbers.json").read_text())["meta"]
    page, errors = _open(chromium, report, SIZES[0])
    try:
        problems = []
        for size in SIZES:
            page.set_viewport_size({"width": size[0], "height": size[1]})
            page.evaluate("() => new Promise((done) => requestAnimationFrame(() => done()))")
            problems += size_problems(page, report, meta, artifacts, size)
        assert not problems, "\n".join(problems)
        assert not errors
    finally:
        page.close()


def test_the_checks_catch_a_runaway_log_axis():
    """The axis checks themselves: a vertical line given as log10 on a log axis (what the
    report once did) drags plotly's range to 1e-68, and they say so."""
    fig = {"axes": {"xaxis": {"type": "log", "range": [-67.8, 4.8]},
                    "yaxis": {"type": "log", "range": [-2.2, 1.7]}},
           "traces": [{"x": [0.05, 0.9], "y": [0.01, 20], "xaxis": "x", "yaxis": "y"}],
           "shapes": [{"xref": "x", "yref": "y domain", "x0": -1.3, "y0": 0}],
           "legend": ["a", "a"]}
    problems = axis_problems(fig)
    assert any("runs far past" in p for p in problems)
    assert any("reference line at None" in p for p in problems)
    # as plotly lays it out: the line clipped to 10^-67.5
    fig["shapes"][0]["x0"] = 10 ** -67.5
    assert any("reference line at -67.5" in p for p in axis_problems(fig))
    assert any("more than once" in p for p in problems)
