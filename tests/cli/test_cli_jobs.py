"""``crackscope jobs``: the jobs of a real store made by a real ``crackscope sweep``, listed
as a table and as JSON, and one job exported to the same files ``sweep`` wrote."""

from __future__ import annotations

import json

import pytest

from crackscope.cli import main


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("jobs")
    db, out = tmp / "store.db", tmp / "sweep-out"
    argv = ["sweep", "--eps0", "0.15,0.2", "--L", "20", "--W", "80", "--a0", "20",
            "--accuracy", "preview", "--workers", "1", "--db", str(db), "--out", str(out),
            "--no-progress"]
    assert main(argv) == 0
    return tmp, db, out


def test_jobs_lists_the_store_and_exports_a_job(swept, capsys):
    tmp, db, out = swept
    capsys.readouterr()
    assert main(["jobs", "--db", str(db), "--json"]) == 0
    (job,) = json.loads(capsys.readouterr().out)
    assert job["status"] == "done" and job["points"] == {"total": 2, "done": 2, "failed": 0}
    assert main(["jobs", "--db", str(db)]) == 0
    listing = capsys.readouterr().out.splitlines()
    assert listing[0].split()[:3] == ["id", "status", "points"]
    assert listing[1].split()[:3] == [job["id"], "done", "2/2"]
    exported = tmp / "exported"
    assert main(["jobs", "--db", str(db), "--export", job["id"], "--out", str(exported)]) == 0
    assert sorted(p.name for p in exported.iterdir()) == ["sweep.csv", "sweep.html", "sweep.json"]
    assert (exported / "sweep.csv").read_text() == (out / "sweep.csv").read_text()


@pytest.mark.parametrize("argv, line", [
    (["jobs", "--db", "missing.db"], "--db: no store at missing.db"),
    (["jobs", "--export", "nope"], "--export: no job 'nope' in the store"),
    (["jobs", "--out", "x"], "--out: goes with --export JOB_ID"),
    (["jobs", "--status", "sleeping"], "--status: invalid choice: 'sleeping'"),
])
def test_jobs_bad_input_is_one_line(swept, argv, line, capsys, monkeypatch):
    tmp, db, _ = swept
    monkeypatch.chdir(tmp)
    if argv[1] != "--db":
        argv = [argv[0], "--db", str(db), *argv[1:]]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and line in err
    assert not (tmp / "jobs-out").exists() and not (tmp / "x").exists()
