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
