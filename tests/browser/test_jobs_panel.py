"""The explorer's jobs panel in headless Chromium against a real server: submit a sweep
from the current parameters, watch it finish, CSV link, cancel button; each browser sees
its own jobs only (its HttpOnly owner cookie) and cancels only its own; ranges past eps_c and bad
fields are refused naming what the user typed; labels line up on a phone."""

from __future__ import annotations


import httpx
import pytest

from crackscope.api.settings import Settings
from crackscope.api.testing import running_server

pytestmark = [pytest.mark.browser, pytest.mark.timeout(150)]



@pytest.fixture
def server(tmp_path):
    settings = Settings(db_path=tmp_path / "jobs.db", warmup=False, workers=1)
    with running_server(settings) as (url, app):
        yield url


@pytest.fixture
def page(server, chromium):
    pg = chromium.new_page()  # a page of its own browser context: its own cookies
    pg.base = server
    yield pg
    pg.close()


def open_sweep_form(page, query: str, start: str, stop: str, num: str, accuracy: str):
    """Load the explorer and fill the jobs panel's sweep form (not yet submitted)."""
    page.goto(f"{page.base}/?{query}")
    page.wait_for_selector("#jobs-panel form.jobs-form", timeout=30_000)
    page.select_option("#jobs-panel select[name=param]", "eps0")
    page.fill("#jobs-panel input[name=start]", start)
    page.fill("#jobs-panel input[name=stop]", stop)
    page.fill("#jobs-panel input[name=num]", num)
    page.select_option("#jobs-panel select[name=accuracy]", accuracy)


def listed(page) -> dict:
    """GET /api/jobs as the page asks it: with its own cookie (its jobs, no others)."""
    return page.evaluate("fetch('/api/jobs').then(r => r.json())")


def test_submit_watch_and_download(page):
    open_sweep_form(page, "L=20&eps0=0.2&acc=preview", "0.15", "0.2", "2", "preview")
    page.fill("#jobs-panel input[name=name]", "from the browser")
    page.click("#jobs-panel button[type=submit]")
    page.wait_for_selector("#jobs-panel li.job-done", timeout=60_000)
    text = page.inner_text("#jobs-panel li.job-done")
    assert "from the browser" in text and "2/2" in text
    # the submit message follows its job to the end, and the plot's legend names it by label
    page.wait_for_function(
        "document.querySelector('#jobs-panel .jobs-message').textContent.includes(': done, ')")
    assert page.text_content("#jobs-panel .jobs-message") == "Job from the browser: done, 2 of 2 points."
    page.wait_for_function("""[...document.querySelectorAll('#vg-plot .legendtext')]
        .some((e) => e.textContent.startsWith('from the browser · L/d 20 · preview'))""", timeout=10_000)
    href = page.get_attribute("#jobs-panel li.job-done a", "href")
    csv = httpx.get(page.base + href).text.splitlines()
    assert len(csv) == 3
    # the current parameters went in: L = 20 and the explorer's W = 8L, a0 = 2L
    assert csv[1].split(",")[8:11] == ["20.0", "160.0", "40.0"]
    # finished points go on the (real) V-G plot: a second panel given its own VGPlot
    n = page.evaluate("""async () => {
        const { VGPlot } = await import('/src/plots/vg.js');
        const { mountJobsPanel } = await import('/src/views/jobs.js');
        const plotDiv = document.createElement('div');
        const panelDiv = document.createElement('div');
        document.body.append(plotDiv, panelDiv);
        const vg = new VGPlot(plotDiv);
        const panel = await mountJobsPanel(panelDiv, { base: '/api/jobs', vgPlot: vg });
        panel.stop();
        return vg.list().filter((p) => p.segment.startsWith('job:') && p.V > 0).length;
    }""")
    assert n == 2
    # a bad sweep is refused with the field named, and nothing is queued
    page.fill("#jobs-panel input[name=start]", "-1")
    page.click("#jobs-panel button[type=submit]")
    page.wait_for_function(
        "document.querySelector('#jobs-panel .jobs-message').textContent.includes('from: ')")
    assert listed(page)["total"] == 1


def test_cancel_button(page):
    open_sweep_form(page, "L=40&eps0=0.15&acc=precise", "0.15", "0.16", "2", "precise")
    page.click("#jobs-panel button[type=submit]")
    page.wait_for_selector("#jobs-panel li.job-running button.job-cancel", timeout=30_000)
    page.click("#jobs-panel li.job-running button.job-cancel")
    page.wait_for_selector("#jobs-panel li.job-cancelled", timeout=10_000)
    jobs = listed(page)["items"]
    assert [j["status"] for j in jobs] == ["cancelled"]


def message(page) -> str:
    return page.text_content("#jobs-panel .jobs-message")


def test_own_jobs_only_and_only_own_cancelled(server, chromium):
    mine = chromium.new_page(strict=True)  # the page under its own policy
    theirs = chromium.new_page(strict=True, viewport={"width": 390, "height": 844})
    refused = []  # what the page's Content-Security-Policy blocked
    for pg in (mine, theirs):
        pg.on("console", lambda m: refused.append(m.text)
              if "Content Security Policy" in m.text else None)
    try:
        mine.base = theirs.base = server
        # slow cracks on a taller strip: the job must still be unfinished when the other browser looks
        open_sweep_form(mine, "L=100&eps0=0.07&acc=precise", "0.07", "0.08", "2", "precise")
        mine.click("#jobs-panel button[type=submit]")
        mine.wait_for_selector("#jobs-panel ul.jobs-list li.job-mine button.job-cancel",
                               timeout=30_000)
        jid = mine.get_attribute("#jobs-panel li.job-mine", "data-job")
        # the owner token is a cookie no script of the page can read
        cookie = next(c for c in mine.context.cookies() if c["name"] == "crackscope_client")
        assert cookie["httpOnly"] and cookie["sameSite"] == "Strict"
        assert "crackscope_client" not in mine.evaluate("document.cookie")
        mine.reload()  # the page lists the job again from its cookie alone
        mine.wait_for_selector(f"#jobs-panel li.job-mine[data-job='{jid}'] button.job-cancel",
                               timeout=30_000)

        theirs.goto(f"{server}/?L=40")
        theirs.wait_for_selector("#jobs-panel .jobs-empty", timeout=30_000)
        assert "No jobs from this browser yet." in theirs.text_content("#jobs-panel ul.jobs-list")
        assert theirs.locator(f"#jobs-panel li[data-job='{jid}']").count() == 0  # not listed
        seen = listed(theirs)
        assert seen["items"] == [] and seen["total"] == 0
        # the server refuses another browser's cancel (its cookie is not the submitter's)
        status = theirs.evaluate(f"fetch('/api/jobs/{jid}', {{method: 'DELETE'}}).then(r => r.status)")
        assert status == 403
        assert httpx.get(f"{server}/api/jobs/{jid}").json()["status"] in ("queued", "running")

        # labels line up on a phone: each field's name sits on its control's row
        rows = theirs.evaluate("""() => [...document.querySelectorAll('#jobs-panel .jobs-field')].map(f => {
            const range = document.createRange(); range.selectNodeContents(f.firstChild);
            const t = range.getBoundingClientRect(), c = f.querySelector('input, select').getBoundingClientRect();
            return [f.firstChild.textContent.trim(), t.top < c.bottom && c.top < t.bottom, t.right <= c.left + 1];
        })""")
        assert rows and all(same_row and left_of for _, same_row, left_of in rows), rows

        mine.click("#jobs-panel li.job-mine button.job-cancel")
        mine.wait_for_selector("#jobs-panel li.job-cancelled", timeout=10_000)
        assert mine.evaluate("typeof Plotly") == "object"  # plotly.js loaded from the server
        assert refused == [], refused
    finally:
        mine.close()
        theirs.close()


def test_range_past_eps_c_and_bad_fields_are_refused_by_name(page):
    open_sweep_form(page, "L=20&eps0=0.2&acc=preview", "0.3", "0.4", "3", "preview")
    page.click("#jobs-panel button[type=submit]")
    page.wait_for_function("document.querySelector('#jobs-panel .jobs-message').textContent.includes('εc')")
    assert message(page).startswith("Not submitted: to: ε0 = 0.4 is at or past εc = 0.35")
    # the server refuses it too (422 naming the range's end), and nothing is queued
    spec = {"base": {"L": 20, "W": 160, "a0": 40}, "param": "eps0", "accuracy": "preview",
            "range": {"start": 0.3, "stop": 0.4, "num": 3}}
    r = httpx.post(page.base + "/api/jobs", json=spec)
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "range", "stop"] and "eps_c" in r.json()["detail"][0]["msg"]
    assert listed(page)["total"] == 0

    # an L the user typed as -5 is reported as L (not the W and a0 the explorer derives)
    page.fill("#L", "-5")
    page.fill("#jobs-panel input[name=stop]", "0.32")
    page.click("#apply")  # the explorer refuses it; the sweep form takes the typed value
    page.click("#jobs-panel button[type=submit]")
    page.wait_for_function("document.querySelector('#jobs-panel .jobs-message').textContent.includes('L (')")
    text = message(page)
    assert "W" not in text and "a0" not in text, text
    assert listed(page)["total"] == 0
