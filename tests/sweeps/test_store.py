"""The SQLite store on a real file, and the job runner over it with the real local pool."""

from __future__ import annotations

import sqlite3

import pytest

from crackscope import __version__
from crackscope.sweeps.executors import LocalPoolExecutor
from crackscope.sweeps.jobs import JobRunner
from crackscope.sweeps.views import job_view, results_csv
from crackscope.sweeps.spec import SweepSpec
from crackscope.sweeps.store import NewPoint, QueueFull, Store

from jobhelpers import instant_spec, tiny_spec


def pts(n, prefix="k"):
    return [NewPoint(f"{prefix}{i}", {"eps0": 0.1 * i}, 0.1 * i) for i in range(n)]


def test_file_is_wal_and_survives_reopen(tmp_path):
    path = tmp_path / "s.db"
    st = Store(path)
    job, created = st.create_job("j1", {"x": 1}, "name", "preview", __version__, pts(3))
    assert created and job["status"] == "queued" and job["n_points"] == 3
    st.close()
    assert path.exists()
    db = sqlite3.connect(path)
    assert db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    db.close()
    st = Store(path)
    assert st.job("j1")["spec"] == {"x": 1}
    assert [p["point_key"] for p in st.job_points("j1")] == ["k0", "k1", "k2"]
    st.close()


def test_create_is_idempotent_and_requeues_cancelled(tmp_path):
    st = Store(tmp_path / "s.db")
    st.create_job("j1", {}, None, "preview", __version__, pts(2))
    job, created = st.create_job("j1", {}, None, "preview", __version__, pts(2))
    assert not created and st.count_jobs() == 1
    assert st.set_status("j1", "cancelled", only_from=("queued", "running"))
    job, created = st.create_job("j1", {}, None, "preview", __version__, pts(2))
    assert created and job["status"] == "queued" and st.count_jobs() == 1
    assert len(st.job_points("j1")) == 2


def test_nothing_half_written(tmp_path):
    st = Store(tmp_path / "s.db")
    bad = [*pts(2), NewPoint("kx", {}, None)]  # NOT NULL value: the last insert fails
    with pytest.raises(sqlite3.IntegrityError):
        st.create_job("j2", {}, None, "preview", __version__, bad)
    assert st.job("j2") is None and st.count_jobs() == 0
    assert st._q("SELECT COUNT(*) FROM job_points")[0][0] == 0
    assert st._q("SELECT COUNT(*) FROM points")[0][0] == 0


def test_queue_limit_is_checked_inside_the_transaction(tmp_path):
    st = Store(tmp_path / "s.db")
    st.create_job("a", {}, None, "preview", __version__, pts(1, "a"), max_active=2)
    st.create_job("b", {}, None, "preview", __version__, pts(1, "b"), max_active=2)
    with pytest.raises(QueueFull):
        st.create_job("c", {}, None, "preview", __version__, pts(1, "c"), max_active=2)
    assert st.job("c") is None and st.point("c0") is None
    # an identical submission is not a new job, so it is never refused
    assert st.create_job("a", {}, None, "preview", __version__, pts(1, "a"), max_active=2)[1] \
        is False
    st.set_status("a", "done")
    assert st.create_job("c", {}, None, "preview", __version__, pts(1, "c"), max_active=2)[1]


def test_result_written_once(tmp_path):
    st = Store(tmp_path / "s.db")
    st.create_job("j", {}, None, "preview", __version__, pts(1))
    assert st.mark_attempt("k0") == 1
    assert st.save_result("k0", {"V": 1.0}, "local")
    assert not st.save_result("k0", {"V": 2.0}, "local")
    p = st.point("k0")
    assert p["result"] == {"V": 1.0} and p["computations"] == 1 and p["attempts"] == 1


def test_requeue_running(tmp_path):
    st = Store(tmp_path / "s.db")
    st.create_job("j", {}, None, "preview", __version__, pts(1))
    st.set_status("j", "running")
    assert st.job("j")["started_at"] is not None
    assert st.requeue_running() == 1 and st.job("j")["status"] == "queued"


@pytest.fixture
def pool():
    ex = LocalPoolExecutor(2)
    yield ex
    ex.close()


def test_runner_serves_identical_points_from_the_store(tmp_path, pool):
    st = Store(tmp_path / "s.db")
    runner = JobRunner(st, pool)
    runner.start()
    try:
        a, _ = runner.submit(SweepSpec(**tiny_spec([0.2, 0.4])))
        assert runner.wait(a["id"], timeout=90)["status"] == "done"
        computed = runner.computed
        assert computed == 2
        # a second job sharing both points and adding one: only the new one is computed
        b, created = runner.submit(SweepSpec(**tiny_spec([0.2, 0.4, 0.5])))
        assert created and b["id"] != a["id"]
        assert runner.wait(b["id"], timeout=60)["status"] == "done"
        assert runner.computed == computed + 1
        for p in st.job_points(b["id"]):
            assert p["computations"] == 1 and p["attempts"] == 1
        # resubmitting the first is idempotent: same id, nothing new
        again, created = runner.submit(SweepSpec(**tiny_spec([0.2, 0.4])))
        assert not created and again["id"] == a["id"]
        view = job_view(st, runner, st.job(b["id"]))
        assert [p["status"] for p in view["points"]] == ["done"] * 3
        r = view["points"][0]["result"]
        assert r["stop_reason"] == "steady" and r["V"] > 0 and r["V_err"] >= 0
        assert view["points"][1]["result"]["stop_reason"] == "instant"
        csv = results_csv(view).splitlines()
        assert csv[0].startswith("index,param,value,status") and len(csv) == 4
    finally:
        runner.stop()
        st.close()


def test_instant_points_and_version_in_key(tmp_path, pool):
    st = Store(tmp_path / "s.db")
    runner = JobRunner(st, pool)
    runner.start()
    try:
        job, _ = runner.submit(SweepSpec(**instant_spec()))
        done = runner.wait(job["id"], timeout=60)
        assert done["status"] == "done"
        for p in st.job_points(job["id"]):
            assert p["result"]["stop_reason"] == "instant"
            assert st.point(p["point_key"])["code_version"] == __version__
    finally:
        runner.stop()
        st.close()


#: the tables of a store written before schema versions (PRAGMA user_version 0)
OLD_SCHEMA = """
CREATE TABLE points (key TEXT PRIMARY KEY, params TEXT NOT NULL, accuracy TEXT NOT NULL,
    code_version TEXT NOT NULL, result TEXT, attempts INTEGER NOT NULL DEFAULT 0,
    computations INTEGER NOT NULL DEFAULT 0, computed_at REAL, executor TEXT);
CREATE TABLE jobs (seq INTEGER PRIMARY KEY AUTOINCREMENT, id TEXT NOT NULL UNIQUE, name TEXT,
    spec TEXT NOT NULL, status TEXT NOT NULL, n_points INTEGER NOT NULL,
    created_at REAL NOT NULL, updated_at REAL NOT NULL, started_at REAL, finished_at REAL,
    error TEXT, submitter TEXT);
CREATE TABLE job_points (job_id TEXT NOT NULL, idx INTEGER NOT NULL, point_key TEXT NOT NULL,
    value REAL NOT NULL, error TEXT, PRIMARY KEY (job_id, idx));
CREATE TABLE job_clients (job_id TEXT NOT NULL, client TEXT NOT NULL,
    PRIMARY KEY (job_id, client));
INSERT INTO points (key, params, accuracy, code_version, attempts) VALUES ('k0', '{}',
    'preview', 'old', 3);
INSERT INTO jobs (id, spec, status, n_points, created_at, updated_at)
    VALUES ('old', '{}', 'queued', 1, 0, 0);
INSERT INTO job_points VALUES ('old', 0, 'k0', 0.1, NULL);
INSERT INTO job_clients VALUES ('old', 'browser-1');
"""


def test_an_old_store_is_migrated_keeping_its_jobs(tmp_path):
    path = tmp_path / "old.db"
    db = sqlite3.connect(path)
    db.executescript(OLD_SCHEMA)
    db.close()
    st = Store(path)
    assert st._q("PRAGMA user_version")[0][0] == 2
    job = st.job("old")
    assert job["status"] == "queued" and job["owner"] is None  # nobody's: read-only
    (p,) = st.pending_points("old")
    assert p["failures"] == 0  # the old dispatch count is no failure of this job
    assert st.count_jobs(owner="anyone") == 0 and st.count_jobs() == 1
    st.close()
    Store(path).close()  # opening it again changes nothing


def test_failures_belong_to_the_job_and_history_is_pruned(tmp_path):
    st = Store(tmp_path / "s.db", keep_ended=2)
    for j in ("a", "b"):
        st.create_job(j, {}, None, "preview", __version__, pts(1, "shared"), owner=j)
    assert st.count_failure("a", "shared0") == 1
    assert [p["failures"] for p in st.pending_points("b")] == [0]  # b's point is untouched
    st.fail_point("a", "shared0", "gave up")
    assert st.point_counts("b")["failed"] == 0
    for j in ("c", "d", "e"):
        st.create_job(j, {}, None, "preview", __version__, pts(1, j), owner=j)
        st.set_status(j, "cancelled")
    assert {r[0] for r in st._q("SELECT id FROM jobs")} == {"a", "b", "d", "e"}
    assert st.point("c0") is None and st.point("d0") is not None  # c's point went with it
    assert st.count_jobs(owner="a") == 1 and st.jobs(owner="e")[0]["id"] == "e"
