"""``crackscope sweep``: local run with outputs, served from the store on a rerun,
--server against a real server, and one-line errors with exit status 2."""

from __future__ import annotations

import csv
import json

import pytest

from crackscope.api.settings import Settings
from crackscope.api.testing import running_server
from crackscope.cli import main

pytestmark = pytest.mark.timeout(120)

ARGS = ["--L", "20", "--W", "80", "--a0", "20", "--accuracy", "preview"]


def sweep_main(argv):
    return main(["sweep", *argv])


def test_local_sweep_writes_csv_json_html(tmp_path, capsys):
    out, db = tmp_path / "out", tmp_path / "s.db"
    rc = sweep_main(["--eps0", "0.15:0.2:3", *ARGS, "--out", str(out), "--db", str(db),
                     "--workers", "2"])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert "3/3 points" in err and "3 computed, 0 from the store" in err
    rows = list(csv.DictReader(open(out / "sweep.csv")))
    assert [float(r["eps0"]) for r in rows] == [0.15, 0.175, 0.2]
    assert all(r["stop_reason"] == "steady" and float(r["V"]) > 0 for r in rows)
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["status"] == "done" and len(doc["points"]) == 3
    html = (out / "sweep.html").read_text()
    assert "plotly" in html and len(html) > 1_000_000  # plotly.js inlined
    assert "<script src=" not in html.replace(" ", "") and 'src="http' not in html
    # the same sweep again is served from the store: nothing computed
    rc = main(["sweep", "--eps0", "0.15,0.175,0.2", *ARGS, "--out", str(out), "--db", str(db)])
    assert rc == 0 and "0 computed, 3 from the store" in capsys.readouterr().err


def test_server_sweep(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("CRACKSCOPE_WORKERS", "1")
    with running_server(Settings(db_path=tmp_path / "srv.db", warmup=False)) as (url, app):
        rc = sweep_main(["--eps0", "0.2,0.4", *ARGS, "--out", str(tmp_path / "o"),
                         "--server", url, "--quiet"])
        assert rc == 0, capsys.readouterr().err
        assert app.state.jobs.store.count_jobs() == 1
    rows = list(csv.DictReader(open(tmp_path / "o" / "sweep.csv")))
    assert [r["stop_reason"] for r in rows] == ["steady", "instant"]


@pytest.mark.parametrize("argv, needle", [
    (["--eps0", "0.1:0.3"], "--eps0: a range is START:STOP:NUM"),
    (["--L", "20"], "sweep exactly one parameter"),
    (["--eps0", "0.1:0.3:3", "--E", "0.1:1:3"], "sweep exactly one parameter"),
    (["--eps0", "0.1,0.2", "--L", "abc"], "--L: not a number"),
    (["--eps0", "0.1,0.2", "--E", "-1"], "--E: Input should be greater than 0"),
    (["--eps0", "0.1,0.2", "--accuracy", "fast"], "--accuracy"),
    (["--eps0", "0.1,0.2", "--L", "20.5"], "L/d must be a whole number"),
    (["--a0", "20,20.5", "--L", "20", "--W", "80"], "--a0: a0=20.5"),
    (["--a0", "20,200", "--L", "20", "--W", "80"], "a0 must be smaller than W"),
    (["--eps0", "0.1,0.2", "--bogus"], "unrecognized arguments"),
    (["--eps0", "0.1,0.2", "--workers", "0"], "--workers"),
])
def test_bad_input_is_one_line_and_exit_2(argv, needle, capsys, tmp_path):
    assert sweep_main([*argv, "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("crackscope sweep: error:"), err
    assert needle in err, err
