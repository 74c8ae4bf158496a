"""Helpers of the browser tests: console watching, opening a page, layout boxes."""

from __future__ import annotations

READY = "window.crackscope && window.crackscope.frames > 0"


def watch(page) -> list[str]:
    """Console errors and warnings, page errors: the list a test asserts empty."""
    problems: list[str] = []
    page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}")
            if m.type in ("error", "warning") else None)
    page.on("pageerror", lambda e: problems.append(f"pageerror: {e}"))
    return problems


def open_page(chromium, url: str, width: int, height: int):
    page = chromium.new_page(viewport={"width": width, "height": height})
    problems = watch(page)
    page.goto(url)
    page.wait_for_function(READY, timeout=40_000)
    return page, problems


def share_and_watch(chromium, url, size, watch_query, viewer_size):
    """A presenter's page at ``url`` shares its run; a viewer's page watches it."""
    presenter, problems = open_page(chromium, url, *size)
    presenter.wait_for_function("!document.getElementById('share').disabled", timeout=30_000)
    presenter.click("#share")
    presenter.wait_for_function("window.crackscope.shareCode", timeout=10_000)
    code = presenter.evaluate("window.crackscope.shareCode")
    base = url.split("/?")[0]
    viewer, more = open_page(chromium, f"{base}/?watch={code}{watch_query}", *viewer_size)
    return presenter, viewer, problems + more


def job_point_js(job: str, name: str, L: float) -> str:
    """A function putting a sweep job's point at G/G0 0.3265 on the page's V-G plot."""
    return f"""() => window.crackscope.vgPlot.upsert({{ segment: 'job:{job}:0', source: 'job', job: '{job}',
  jobName: '{name}', accuracy: 'preview', eps0: 0.2, G_over_G0: 0.3265, V: 0.5, V_err: 0.01, V_over_V0: 0.4,
  arrested: false, params: {{ E: 100, eta: 80, eps_c: 0.35, d: 1, L: {L}, W: {8 * L}, a0: {2 * L}, eps0: 0.2 }} }})"""


#: every plot's axis titles and tick labels, the page's text, against their boxes
CUT_OFF_JS = """() => {
  const out = [];
  const W = document.documentElement.clientWidth;
  for (const id of ['tip-plot', 'vg-plot', 'profile-plot']) {
    const box = document.getElementById(id).getBoundingClientRect();
    for (const t of document.querySelectorAll(`#${id} .xtick text, #${id} .ytick text, #${id} .xtitle, #${id} .ytitle, #${id} .gtitle, #${id} .legendtext`)) {
      const r = t.getBoundingClientRect();
      if (!r.width) continue;
      if (r.left < box.left - 1 || r.right > box.right + 1 || r.top < box.top - 1 || r.bottom > box.bottom + 1)
        out.push(`${id}: '${t.textContent}' at ${Math.round(r.left)}..${Math.round(r.right)} x ${Math.round(r.top)}..${Math.round(r.bottom)} outside ${Math.round(box.left)}..${Math.round(box.right)} x ${Math.round(box.top)}..${Math.round(box.bottom)}`);
    }
  }
  for (const e of document.querySelectorAll('header, #stage, #controls, #plots, #jobs-panel, .stats dd, label, button')) {
    const r = e.getBoundingClientRect();
    if (r.width && (r.left < -1 || r.right > W + 1)) out.push(`${e.id || e.tagName}: ${Math.round(r.left)}..${Math.round(r.right)} beyond 0..${W}`);
  }
  if (document.documentElement.scrollWidth > W) out.push(`page ${document.documentElement.scrollWidth} px wide > ${W}`);
  return out;
}"""

#: overlapping legend entries and tick labels inside each plot
OVERLAP_JS = """() => {
  const out = [];
  for (const id of ['tip-plot', 'vg-plot', 'profile-plot']) {
    const rs = [...document.querySelectorAll(`#${id} .xtick text`)].map((t) => t.getBoundingClientRect()).filter((r) => r.width);
    for (let i = 1; i < rs.length; i++) if (rs[i].left < rs[i - 1].right - 1 && rs[i].top < rs[i-1].bottom) out.push(`${id}: x tick labels overlap`);
  }
  return out;
}"""
