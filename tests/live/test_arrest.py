"""The arrest preset, scripted (``live/scripted.py``, so it repeats exactly): the stop
comes at the first step the rule holds (``trackers.arrest_time``: below the lower bound,
a few bonds' time at the slowest speed the model allows), says when, and the last stats before the stop show that same instant."""

from __future__ import annotations

import pytest

from crackscope.live.messages import as_page_writes
from crackscope.live.scripted import ScriptedSession
from crackscope.live.work import ARREST_RULE_WORDS, NO_STEADY_CRACK
from crackscope.run import run_point
from crackscope.steperror import single_run_sites_per_step
from crackscope.window import Window

pytestmark = pytest.mark.timeout(120)


def test_the_arrest_stops_when_due_and_its_message_and_stats_agree():
    run = ScriptedSession()
    run.control(type="start", scene="arrest")
    session, sim = run.session, run.session.sim
    p = session.p
    run.run_until(lambda: False)  # until it is no longer running
    assert session.state == "arrested"
    stop, = run.of_type("stopped")
    assert stop["reason"] == "arrested"
    t_last = session.segment.t_last_tip
    due = session.run.tip_stops.arrest_after
    assert session.run.tip_stops.arrest_rule == "below_bound" and due < p.relaxation_time
    assert stop["t"] == sim.t and stop["idle"] == pytest.approx(sim.t - t_last, abs=1e-9)
    assert due <= stop["idle"] < due + 1.5 * sim.dt  # the first step past the rule, not a chunk on
    tau = p.eta / p.E
    assert f"at t/τ = {as_page_writes(sim.t / tau)} " in stop["message"]
    since = "the start" if t_last <= 0 else f"t/τ = {as_page_writes(t_last / tau)}"
    assert f"not moved since {since}, for {ARREST_RULE_WORDS['below_bound']} " \
        f"({as_page_writes(due / tau)} τ, τ = η/E)" in stop["message"]
    assert stop["message"].endswith(f"{NO_STEADY_CRACK})")
    after = run.messages[run.messages.index(stop) + 1:]
    stats = [m for m in after if m["type"] == "stats"]
    assert stats and stats[0]["t"] == stop["t"] and stats[0]["state"] == "arrested"
    assert stats[0]["V"] == 0
    points = run.of_type("point")
    assert points[-1]["arrested"] and points[-1]["final"]
    assert run.messages.index(points[-1]) < run.messages.index(stop)
    assert session.out.force_frame  # the session's loop sends a frame of that instant next


def test_a_scripted_arrest_repeats_exactly():
    stops = []
    for _ in range(2):
        run = ScriptedSession()
        run.control(type="start", scene="arrest")
        run.run_until(lambda: False)
        stops.append(run.of_type("stopped"))
    assert stops[0] == stops[1]


# what JavaScript's toPrecision(5) writes (the page's t/τ read-out)
@pytest.mark.parametrize("x, page", [(10000.125, "10000"), (9985.5, "9985.5"), (3.6, "3.6000"),
                                     (0.0036, "0.0036000"), (0, "0.0000"), (123456.0, "1.2346e+5"),
                                     (99999.9, "1.0000e+5"), (1.2345e-8, "1.2345e-8")])
def test_times_in_messages_are_written_as_the_page_writes_them(x, page):
    assert as_page_writes(x) == page


@pytest.mark.parametrize("start", [{"scene": "arrest"},
                                   {"params": {"L": 20, "W": 200, "a0": 40, "eps0": 0.09}}])
def test_the_batch_run_and_the_live_session_arrest_at_the_same_step(start):
    """One stop rule (``trackers.TipStops``): a run_point of the session's lattice, preset,
    window and step stops where the scripted session does, though their chunks differ."""
    run = ScriptedSession()
    run.control(type="start", **start)
    run.run_until(lambda: False)
    live = run.session
    acc = live.run.acc
    batch = run_point(live.p, acc.with_(window=acc.window or Window(), start="homogeneous",
                                         sites_per_step=single_run_sites_per_step(acc)),
                      effects=live.handler.effects)
    stop, = run.of_type("stopped")
    assert stop["reason"] == batch.stop_reason == "arrested"
    assert (live.sim.steps, live.sim.t) == (batch.steps, batch.sim_time)
    assert stop["t"] == batch.sim_time
