"""The explorer's jobs panel in headless Chromium against a real server: submit a sweep
from the current parameters, watch it finish, CSV link, cancel button."""

from __future__ import annotations


import httpx
import pytest

from crackscope.api.settings import Settings
from crackscope.api.testing import running_server

pytestmark = [pytest.mark.browser, pytest.mark.timeout(150)]



@pytest.fixture
def page(tmp_path, chromium):
    settings = Settings(db_path=tmp_path / "jobs.db", warmup=False, workers=1)
    with running_server(settings) as (url, app):
        pg = chromium.new_page()
        pg.base = url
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


def test_submit_watch_and_download(page):
    open_sweep_form(page, "L=20&eps0=0.2&acc=preview", "0.15", "0.2", "2", "preview")
    page.fill("#jobs-panel input[name=name]", "from the browser")
    page.click("#jobs-panel button[type=submit]")
    page.wait_for_selector("#jobs-panel li.job-done", timeout=60_000)
    text = page.inner_text("#jobs-panel li.job-done")
    assert "from the browser" in text and "2/2" in text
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
        "document.querySelector('#jobs-panel .jobs-message').textContent.includes('range.start')")
    assert httpx.get(page.base + "/api/jobs").json()["total"] == 1


def test_cancel_button(page):
    open_sweep_form(page, "L=40&eps0=0.15&acc=precise", "0.15", "0.16", "2", "precise")
    page.click("#jobs-panel button[type=submit]")
    page.wait_for_selector("#jobs-panel li.job-running button.job-cancel", timeout=30_000)
    page.click("#jobs-panel li.job-running button.job-cancel")
    page.wait_for_selector("#jobs-panel li.job-cancelled", timeout=10_000)
    jobs = httpx.get(page.base + "/api/jobs").json()["items"]
    assert [j["status"] for j in jobs] == ["cancelled"]
