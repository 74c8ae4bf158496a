"""crackscope reproduce: the pieces on tiny inputs (default suite), the quick report end to
end (slow), and reuse of stored points (no point computed twice)."""

from __future__ import annotations

import json
import math
import sqlite3
import time

import numpy as np
import pytest

from crackscope.accuracy import PRESETS, get_accuracy
from crackscope.observers.shape import tip_shape_run
from crackscope.params import RunParams
from crackscope.cli import main
from crackscope.reproduce import run_reproduction
from crackscope.reproduce.cache import ResultCache, task_key
from crackscope.reproduce.plan import TINY, eps0_for, regime_G
from crackscope.reproduce.axes import grid, log_ticks, panel_axes, styles, tick_label
from crackscope.reproduce.report import TOL
from reporthelpers import tiny_report


def test_tip_shape_before_is_at_threshold_and_after_opens():
    p = RunParams(L=16, W=128, a0=32, eps0=0.25)
    s = tip_shape_run(p, get_accuracy("standard"), advance=6, span=6)
    cols = s.columns
    i0, i1 = cols.index(0), cols.index(1)
    assert s.before[i0] == pytest.approx(1.0, abs=1e-9)   # the tip bond at eps_c d
    assert s.before[i1] < 1.0                              # the new tip below threshold
    assert s.after[i1] > s.before[i1]                      # ... rising after the break
    assert s.t_after > s.t_break and s.period > 0
    # opening grows behind the tip, ahead it tends to eps0/eps_c
    assert s.before[0] > s.before[i0] > s.before[-1]
    assert s.before[-1] == pytest.approx(0.25 / 0.35, rel=0.05)


def test_plan_helpers():
    assert eps0_for(0.3, 0.35) == float(f"{0.35 * 0.3 ** 0.5:.12g}")
    g = regime_G(2.4, 200)
    assert len(g) == 7 and g[0] == pytest.approx(3 * 2.4 / 200) and g[-1] == pytest.approx(0.5)


def test_cache_counts_once(tmp_path):
    c = ResultCache(tmp_path / "s.db")
    k = task_key("static", {"n": 1})
    assert c.get(k) is None
    assert c.put(k, "static", {"n": 1}, {"x": 1.0}, 0.1)
    assert c.get(k) == {"x": 1.0}
    assert c.counts()["static"]["max_computations"] == 1


def test_cli_bad_input(capsys, tmp_path):
    assert main(["reproduce", "--bogus"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("crackscope reproduce: error:")
    assert main(["reproduce", "--workers", "0", "--out", str(tmp_path / "o")]) == 2
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["reproduce", "--out", str(f)]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 2
    assert main(["reproduce", "--only", "fig9", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "'fig9'" in err[0]
    assert all(name in err[0] for name in ("fig3", "nu", "inertia", "k1", "k2", "upper"))
    assert not (tmp_path / "o").exists()


def test_only_one_figure_comes_from_the_store_and_says_so(tmp_path):
    """--only fig3 on a store that holds it: nothing computed, and the report (one figure,
    no table rows it did not compute) says how many points came from the store and states
    the wall time by the clock it was given."""
    _, store, full = tiny_report()
    out = tmp_path / "only"
    doc = run_reproduction(TINY, out, store, workers=1, quiet=True, only=["fig3"],
                           started=time.monotonic() - 1000.0)
    meta = doc["meta"]
    assert meta["only"] == ["fig3"] and meta["points"]["computed"] == 0
    assert 0 < meta["points"]["total"] < full["meta"]["points"]["total"]
    assert meta["tasks"] == {"computed": 0, "total": 2}
    assert 1000.0 <= meta["wall_s"] < 1000.0 + 600
    assert sorted(p.name for p in out.glob("*.png")) == ["fig3.png"]
    assert "fig3" in doc and "fig1" not in doc and doc["table"] == []
    page = (out / "index.html").read_text()
    assert f"{meta['wall_s']:.1f} s from the command's start" in page
    assert "only fig3" in page and f"0 of {meta['points']['total']} V–G points" in page


def test_panel_axes_follow_the_data_and_share_them():
    """Ranges from the series and the reference lines; values <= 0 left off a log axis
    (plotly would clip them ten spans down); 1-2-5 ticks, at most seven."""
    panel = {"xlog": True, "ylog": True, "vlines": [{"x": 0.048, "name": "k1 d/L"}],
             "series": [{"name": "a", "x": [0.1, 0.9, 0.0], "y": [0.01, 20.0, -1.0]}]}
    ax = panel_axes(panel)
    lo, hi = ax["x"]["range"]
    assert 0.03 < lo < 0.048 and 0.9 < hi < 1.2
    lo, hi = ax["y"]["range"]
    assert 0.005 < lo < 0.01 and 20 < hi < 40
    assert ax["y"]["ticks"] == [0.01, 0.1, 1.0, 10.0]
    assert log_ticks(0.04, 1.0) == [0.05, 0.1, 0.2, 0.5, 1.0]
    assert len(log_ticks(1e-9, 0.1)) <= 7
    assert tick_label(1e-8, "html") == "10<sup>-8</sup>" and tick_label(0.02, "tex") == "0.02"
    flat = panel_axes({"series": [{"name": "b", "x": [2.0, 2.0], "y": [1.0, 1.0]}]})
    assert flat["x"]["range"][0] < 2.0 < flat["x"]["range"][1] and flat["x"]["ticks"] is None


def test_a_series_keeps_its_style_across_panels():
    """One style (colour, marker, legend entry) per name in every panel; a model line
    ``like`` its data takes the data's; reference lines get their own."""
    fig = {"panels": [
        {"series": [{"name": "d=1"}, {"name": "d=2"}, {"name": "steady d=2", "like": "d=2"}]},
        {"series": [{"name": "d=2"}, {"name": "d=1"}], "vlines": [{"x": 1, "name": "k1"}]}]}
    assert styles(fig) == {"d=1": 0, "d=2": 1, "k1": 2, "steady d=2": 1}
    assert grid(4) == (2, 2) and grid(3) == (1, 3) and grid(5) == (2, 3) and grid(1) == (1, 1)


def test_rerun_reuses_every_stored_point(tmp_path):
    """A tiny reproduction twice: the second computes nothing, and the store shows every
    V-G point and every task computed exactly once."""
    _, store, first = tiny_report()
    assert first["meta"]["points_computed"] > 0 and first["meta"]["tasks_computed"] > 0
    second = run_reproduction(TINY, tmp_path / "b", store, workers=1, quiet=True)
    assert second["meta"]["points_computed"] == 0
    assert second["meta"]["tasks_computed"] == 0
    db = sqlite3.connect(store)
    n_pts, max_comp, missing = db.execute(
        "SELECT COUNT(*), MAX(computations), SUM(result IS NULL) FROM points").fetchone()
    assert n_pts == first["meta"]["points_computed"] and max_comp == 1 and missing == 0
    n_tasks, max_t = db.execute(
        "SELECT COUNT(*), MAX(computations) FROM reproduce_results").fetchone()
    assert n_tasks == first["meta"]["tasks_computed"] and max_t == 1
    # the same numbers both times
    assert first["table"] == second["table"]
    for name in ("index.html", "numbers.json", "fig1.png", "fig3.png", "fig5.png"):
        assert (tmp_path / "b" / name).exists()
    # up to the upper end the time-stepped V meets the exact solver within standard's bound
    upper = second["upper"]["time_stepped"]
    assert [row["G_over_G0"] for row in upper] == list(TINY.upper_G)
    for row in upper:
        assert abs(row["rel_diff"]) <= PRESETS["standard"].V_bound and not row["step_limited"]
    # the exact symmetries: Fig. 3's series collapse exactly
    for v in second["fig3"]["collapse_spread"].values():
        assert v["rel_spread"] < 1e-9


@pytest.mark.slow
def test_quick_report_end_to_end(tmp_path):
    out = tmp_path / "quick"
    assert main(["reproduce", "--quick", "--out", str(out), "--quiet"]) == 0
    doc = json.loads((out / "numbers.json").read_text())
    assert TOL["k2"][0] <= doc["fig5"]["k2"] <= TOL["k2"][1]
    assert TOL["k1"][0] <= doc["k1"]["k1"] <= TOL["k1"][1]
    paper = {100: 1.25, 200: 1.23, 400: 1.13}
    ex = {r["L_over_d"]: r["nu"] for r in doc["beyond"]["exponents"]}
    for n, nu in paper.items():
        assert abs(ex[n] - nu) <= TOL["nu"]
    assert doc["checks"]["all"] is True
    page = (out / "index.html").read_text()
    # plotly.js inlined: no external script (the bundle itself names a CDN only for geo maps)
    assert "<script src=" not in page and "Plotly" in page and len(page) > 3_000_000
    assert doc["upper"]["time_stepped_max_rel_diff"] <= 0.005
    for f in ("fig1", "fig2", "fig3", "fig4", "fig5", "nu", "inertia", "upper"):
        assert (out / f"{f}.png").stat().st_size > 10_000
    # Fig. 4: the lattice unit collapses the d series, the paper's does not
    f4 = doc["fig4"]
    assert f4["fig4a_ratio_max_min_lattice_unit"] < 1.01
    assert f4["fig4a_ratio_max_min_paper_unit"] > 3.5
    # time stepping agrees with the exact steady solver
    assert doc["fig3"]["max_rel_diff_vs_steady"] < 0.05
    assert math.isfinite(doc["k1"]["k1"]) and np.isfinite(doc["fig5"]["slope"])
