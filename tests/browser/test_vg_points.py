"""The V–G plot's points in the real page: each knows its source, L/d, accuracy and step;
repeats merge; one lower bound per L/d; step-limited points hollow; the CSV carries it all."""

from __future__ import annotations

import pytest

from pagehelpers import watch

pytestmark = [pytest.mark.browser, pytest.mark.timeout(60)]

#: the opening of a page script: a V–G plot of its own, ``vg``, in a 600 × 400 box
NEW_PLOT = """async () => {
        const { VGPlot } = await import('/src/plots/vg.js');
        const div = document.createElement('div');
        div.style.width = '600px'; div.style.height = '400px';
        document.body.append(div);
        const vg = new VGPlot(div);"""


def plot_page(live_server, chromium):
    """A paused page with plotly loaded, and the list its problems go to."""
    page = chromium.new_page(viewport={"width": 1280, "height": 800})
    problems = watch(page)
    page.goto(f"{live_server}/?L=40&paused=1")
    page.wait_for_function("window.Plotly && document.querySelector('#vg-plot .main-svg')")
    return page, problems


def test_points_carry_their_provenance(live_server, chromium):
    page, problems = plot_page(live_server, chromium)
    out = page.evaluate(NEW_PLOT + """
        vg.setLattice({ d: 1, L: 40 });
        const params = (L, eps0) => ({ E: 100, eta: 80, eps_c: 0.35, d: 1, L, W: 8 * L, a0: 2 * L, eps0 });
        const live = (seg, eps0, V) => ({ segment: `live:${seg}`, source: 'live', accuracy: 'preview', dt: 0.18,
            eps0, G_over_G0: (eps0 / 0.35) ** 2, V, V_err: 0.01, V_over_V0: V / 1.25, arrested: false, params: params(40, eps0) });
        vg.upsert(live(1, 0.2, 0.6));
        vg.upsert(live(1, 0.2, 0.61));   // the same segment refreshed
        vg.upsert(live(5, 0.2, 0.62));   // the same point again, after a reset
        vg.upsert(live(6, 0.25, 0.9));
        vg.upsert({ segment: 'job:abc123:0', source: 'job', job: 'abc123', accuracy: 'standard', dt: 0.1,
            eps0: 0.3, G_over_G0: (0.3 / 0.35) ** 2, V: 3, V_err: 0.02, V_over_V0: 2.4, arrested: false,
            step_limited: true, params: params(100, 0.3) });
        vg.setLive(0.2, 0.5);  // the run now: its own mark and legend entry, never hollow
        vg.draw();
        const now = div.data.find(t => (t.name || '').startsWith('now'));
        const traces = div.data.filter(t => t.mode === 'markers' && t.x.length && t !== now);
        const bounds = div.data.filter(t => (t.text || '').toString().startsWith('lower bound'));
        return { n: vg.list().length, merged: vg.list().map(p => p.merged),
                 names: traces.map(t => t.name), symbols: traces.map(t => t.marker.symbol),
                 colours: traces.map(t => t.marker.color), bounds: bounds.map(t => t.x[0]),
                 legend: [...div.querySelectorAll('.legendtext')].map(e => e.textContent), csv: vg.csv(),
                 now: [now.name, now.marker.symbol, now.marker.color] };
    }""")
    assert out["n"] == 3 and out["merged"] == [2, 1, 1]
    assert "this run · L/d 40 · preview" in out["names"]
    assert "job abc123 · L/d 100 · standard · step-limited (hollow)" in out["names"]
    assert out["legend"][:2] == out["names"][:2]
    live_i = out["names"].index("this run · L/d 40 · preview")
    job_i = 1 - live_i
    assert out["colours"][live_i] != out["colours"][job_i]
    assert all(s.endswith("-open") for s in out["symbols"][job_i])       # step-limited: hollow
    assert not any(s.endswith("-open") for s in out["symbols"][live_i])
    assert out["symbols"][live_i][0] != out["symbols"][job_i][0].removesuffix("-open")  # L/d
    now_name, now_symbol, now_colour = out["now"]
    assert now_colour.startswith("rgba(") and float(now_colour.rstrip(")").split(",")[-1]) < 1  # a point under it shows
    assert now_name in out["legend"] and "not yet a point" in now_name
    assert not now_symbol.endswith("-open") and now_symbol not in {
        s.removesuffix("-open") for syms in out["symbols"] for s in syms}
    assert sorted(out["bounds"]) == [pytest.approx(2.4 / 100), pytest.approx(2.4 / 40)]
    rows = [r.split(",") for r in out["csv"].strip().splitlines()]
    head = rows[0]
    job_row = dict(zip(head, next(r for r in rows[1:] if r[0] == "job")))
    assert job_row["job"] == "abc123" and job_row["accuracy"] == "standard"
    assert job_row["step_limited"] == "true" and job_row["L_over_d"] == "100" and job_row["dt"] == "0.1"
    page.close()
    assert not problems, problems


def test_two_jobs_at_one_point_both_show_by_label(live_server, chromium):
    """Repeats merge within a source; two jobs that computed the same point keep a point
    each, named by their labels."""
    page, problems = plot_page(live_server, chromium)
    out = page.evaluate(NEW_PLOT + """
        const params = { E: 100, eta: 80, eps_c: 0.35, d: 1, L: 40, W: 320, a0: 80, eps0: 0.2 };
        const job = (id, name, i) => ({ segment: `job:${id}:${i}`, source: 'job', job: id, jobName: name,
            accuracy: 'preview', eps0: 0.2, G_over_G0: 0.3265, V: 0.6, V_err: 0.01, V_over_V0: 0.48,
            arrested: false, params });
        vg.upsert(job('aaa111', 'morning class', 0));
        vg.upsert(job('bbb222', 'afternoon class', 0));
        vg.upsert(job('bbb222', 'afternoon class', 1));  // the same point twice in one job: merged
        vg.draw();
        return { merged: vg.list().map((p) => [p.jobName, p.merged]),
                 legend: [...div.querySelectorAll('.legendtext')].map((e) => e.textContent) };
    }""")
    assert sorted(out["merged"]) == [["afternoon class", 2], ["morning class", 1]]
    assert any(t.startswith("morning class · L/d 40") for t in out["legend"]), out
    assert any(t.startswith("afternoon class · L/d 40") for t in out["legend"]), out
    page.close()
    assert not problems, problems
