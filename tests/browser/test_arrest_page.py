"""The arrest preset in the page: below the lower bound the header says at once that no
steady crack exists there; the stop's message, the t/τ read-out and the Play button
agree, and they change when the stop arrives (not a stats period or a frame later),
which is a few bonds' time of the slowest crack after the start (``trackers.arrest_time``),
not the strip's relaxation time."""

from __future__ import annotations

import pytest

from pagehelpers import open_page

pytestmark = [pytest.mark.browser, pytest.mark.timeout(150)]

#: from now on, each change of the button or the state read-out and the stop's arrival
RECORD = """() => {
  const log = window.arrestLog = [];
  const $ = (id) => document.getElementById(id).textContent;
  const snap = (what, extra = {}) => log.push({ what, at: performance.now(), play: $('play'),
    state: $('stat-state'), t: $('stat-t'), message: $('message'), ...extra });
  const tau = () => window.crackscope.started().params.eta / window.crackscope.started().params.E;
  window.crackscope.socket.on('stopped', (m) => snap('stopped', { stop_t: (m.t / tau()).toPrecision(5) }));
  let last = '';
  const poll = () => {
    const key = [$('play'), $('stat-state'), $('stat-t')].join('|');
    if (key !== last) { last = key; snap('change'); }
    requestAnimationFrame(poll);
  };
  poll();
}"""


def test_the_arrest_message_read_out_and_button_agree_when_the_stop_arrives(live_server, chromium,
                                                                          artifacts):
    page, problems = open_page(chromium, f"{live_server}/?scene=arrest", 1280, 800)
    assert page.text_content("#stat-state") == "running"
    assert "below the lower bound: no steady crack exists here" in page.text_content("#message")
    page.evaluate(RECORD)
    page.wait_for_function("document.getElementById('stat-state').textContent === 'arrested'",
                           timeout=60_000)
    page.wait_for_timeout(500)
    log = page.evaluate("window.arrestLog")
    stop = next(e for e in log if e["what"] == "stopped")
    assert all(e["play"] == "Pause" for e in log if e["at"] < stop["at"]), log  # not before the stop
    shown = next(e for e in log if e["at"] >= stop["at"] and e["t"] == stop["stop_t"])
    assert shown["at"] - stop["at"] < 1000, log  # the frame of that instant follows the stop
    final = log[-1]
    assert final["play"] == "Play" and final["state"] == "arrested" and final["t"] == stop["stop_t"]
    assert f"t/τ = {stop['stop_t']} the tip had not moved" in final["message"], final["message"]
    assert "no steady crack exists below it" in final["message"], final["message"]
    started = page.evaluate("window.crackscope.started().derived")
    tau = started["tau"]
    assert float(stop["stop_t"]) * tau < 0.5 * started["relaxation_time"]  # not the old rule
    page.screenshot(path=artifacts / "arrest_page_1280x800.png")
    page.close()
    assert not problems, problems
