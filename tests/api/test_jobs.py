"""/api/jobs through the real app (create_app, its lifespan, a real SQLite file, the
real local process pool): submit, watch, results, CSV, paging, 422, 429, cancel."""

from __future__ import annotations

import sqlite3
import time

import pytest
from fastapi.testclient import TestClient

from crackscope.api.app import create_app

from jobhelpers import instant_spec, tiny_spec, wait_job

pytestmark = pytest.mark.timeout(120)

#: a point that runs far longer than the test waits (full strip, smallest step)
LONG = {"base": {"L": 100, "W": 800, "a0": 100}, "param": "eps0", "values": [0.06],  # slow
        "accuracy": "precise"}


def count_jobs(db) -> int:
    con = sqlite3.connect(db)
    try:
        return con.execute("SELECT COUNT(*) FROM jobs").fetchone()[0]
    finally:
        con.close()


@pytest.fixture
def client(job_env):
    with TestClient(create_app(job_env)) as c:
        c.db = job_env.db_path
        yield c


def test_submit_watch_results_csv(client):
    r = client.post("/api/jobs", json={**tiny_spec([0.2, 0.5]), "name": "two"})
    assert r.status_code == 201, r.text
    job = r.json()
    assert job["status"] in ("queued", "running") and job["progress"]["total"] == 2
    assert r.headers["location"] == f"/api/jobs/{job['id']}"
    done = wait_job(client, job["id"])
    assert done["status"] == "done" and done["name"] == "two"
    assert done["progress"] == {"total": 2, "done": 2, "failed": 0, "running": 0,
                                "fraction": 1.0}
    for p in done["points"]:
        res = p["result"]
        assert set(res) >= {"V", "V_err", "G_over_G0", "V_over_V0", "stop_reason", "wall_s"}
    assert done["points"][0]["result"]["stop_reason"] == "steady"
    assert done["points"][1]["result"]["V"] == "inf"  # strict JSON for an instant crack
    csv = client.get(f"/api/jobs/{job['id']}/results.csv")
    assert csv.status_code == 200 and csv.headers["content-type"].startswith("text/csv")
    lines = csv.text.splitlines()
    assert len(lines) == 3 and lines[1].split(",")[2] == "0.2"
    # the same sweep again: the same job, 200, nothing recomputed
    again = client.post("/api/jobs", json=tiny_spec([0.2, 0.5]))
    assert again.status_code == 200 and again.json()["id"] == job["id"]
    assert count_jobs(client.db) == 1


def test_paging(client):
    ids = []
    for v in (0.36, 0.37, 0.38):
        r = client.post("/api/jobs", json=instant_spec([v]))
        assert r.status_code == 201
        ids.append(r.json()["id"])
    page = client.get("/api/jobs", params={"limit": 2}).json()
    assert page["total"] == 3 and [j["id"] for j in page["items"]] == ids[::-1][:2]
    rest = client.get("/api/jobs", params={"limit": 2, "offset": 2}).json()
    assert [j["id"] for j in rest["items"]] == ids[:1]
    for i in ids:
        wait_job(client, i)
    done = client.get("/api/jobs", params={"status": "done"}).json()
    assert done["total"] == 3
    assert client.get("/api/jobs", params={"limit": 0}).status_code == 422
    assert client.get("/api/jobs", params={"status": "nope"}).status_code == 422


@pytest.mark.parametrize("body, loc", [
    ({**tiny_spec(), "base": {"L": 20.5, "W": 80, "a0": 20}}, ["body", "base"]),
    ({**tiny_spec(), "base": {"L": -1}}, ["body", "base", "L"]),
    (tiny_spec([0.2, -0.1]), ["body", "values", 1]),
    ({**tiny_spec(), "param": "mass"}, ["body", "param"]),
    ({**tiny_spec(), "accuracy": "fast"}, ["body", "accuracy"]),
    ({**tiny_spec(), "param": "a0", "values": [20, 20.5]}, ["body", "values", 1]),
    ({"base": {"L": 20, "W": 80, "a0": 20}, "range": {"start": 0.1, "stop": 0.3, "num": 0}},
     ["body", "range", "num"]),
    ({"base": {"L": 20, "W": 80, "a0": 20}, "range": {"start": 0.1, "stop": 0.3, "num": 9}},
     ["body", "range", "num"]),  # over CRACKSCOPE_MAX_POINTS_PER_JOB=8
    ({"base": {"L": 2000, "W": 16000, "a0": 400}, "values": [0.2]}, ["body", "base"]),
    ({"scene": "inertia-demo", "values": [0.2]}, ["body", "scene"]),
])
def test_bad_spec_is_422_naming_the_field(monkeypatch, job_env, body, loc):
    with TestClient(create_app(job_env.model_copy(update={"max_points_per_job": 8}))) as c:
        r = c.post("/api/jobs", json=body)
        assert r.status_code == 422, r.text
        locs = [d["loc"] for d in r.json()["detail"]]
        assert any(l[:len(loc)] == loc for l in locs), locs
        assert count_jobs(job_env.db_path) == 0  # nothing written


def test_full_queue_is_429_and_cancel_is_prompt(monkeypatch, job_env, warm_kernels):
    """A cancel stops a running point promptly (a worker still compiling its kernels on a
    cold cache only looks at the cancel once it runs: hence the warm kernels)."""
    with TestClient(create_app(job_env.model_copy(update={"max_queued_jobs": 1}))) as c:
        r = c.post("/api/jobs", json=LONG)
        assert r.status_code == 201
        jid = r.json()["id"]
        full = c.post("/api/jobs", json=instant_spec())
        assert full.status_code == 429 and "CRACKSCOPE_MAX_QUEUED_JOBS" in full.json()["detail"]
        assert full.headers.get("retry-after")
        assert count_jobs(job_env.db_path) == 1
        # the same job again is not a new job: never refused
        assert c.post("/api/jobs", json=LONG).status_code == 200

        running = wait_job(c, jid, timeout=60, until=lambda j: j["progress"]["running"] == 1)
        assert running["status"] == "running"
        cadence = chunk_cadence(c, jid)  # the point looks at its cancel flag this often
        deadline = max(5.0, 2.0 + 8 * cadence)
        t0 = time.monotonic()
        d = c.delete(f"/api/jobs/{jid}")
        assert d.status_code == 200 and d.json()["status"] == "cancelled"
        stopped = wait_job(c, jid, timeout=2 * deadline,
                           until=lambda j: j["progress"]["running"] == 0)
        latency = time.monotonic() - t0
        assert latency < deadline, f"cancel took {latency:.2f} s, its point steps every {cadence:.2f} s"
        assert stopped["status"] == "cancelled"
        assert stopped["points"][0]["status"] == "pending" and "result" not in stopped["points"][0]
        time.sleep(0.5)
        assert c.get(f"/api/jobs/{jid}").json()["status"] == "cancelled"
        assert c.delete(f"/api/jobs/{jid}").status_code == 200  # cancelling again: no-op
        # the queue has room again
        ok = c.post("/api/jobs", json=instant_spec())
        assert ok.status_code == 201
        assert wait_job(c, ok.json()["id"])["status"] == "done"
        assert c.delete(f"/api/jobs/{ok.json()['id']}").status_code == 409
        print(f"cancel latency {latency:.2f} s (the point's chunks: {cadence:.2f} s)")


def chunk_cadence(c, jid: str, changes: int = 4, timeout: float = 60.0) -> float:
    """The longest wall time between changes of the running point's progress (reported
    after a compiled chunk, at most every ``run.PROGRESS_EVERY_S``, as the tip advances):
    at least one chunk apart, and the engine looks at a cancel after each chunk, so a
    cancel waits at most about this long, at whatever load the machine has."""
    seen, longest = None, 0.0
    t0 = last = time.monotonic()
    while changes > 0 and time.monotonic() - t0 < timeout:
        (point,) = c.get(f"/api/jobs/{jid}").json()["points"]
        now = time.monotonic()
        if point.get("progress") != seen:
            if seen is not None:
                longest, changes = max(longest, now - last), changes - 1
            seen, last = point.get("progress"), now
        time.sleep(0.05)
    assert changes == 0, "the point reported no progress"
    return longest


def test_unknown_job(client):
    assert client.get("/api/jobs/nope").status_code == 404
    assert client.delete("/api/jobs/nope").status_code == 404
    assert client.get("/api/jobs/nope/results.csv").status_code == 404


def test_unreachable_dask_is_503_not_a_dead_server(job_env, monkeypatch):
    from jobhelpers import free_port

    settings = job_env.model_copy(update={"dask_address": f"tcp://127.0.0.1:{free_port()}"})
    import crackscope.sweeps.executors as ex

    monkeypatch.setattr(ex, "DASK_CONNECT_TIMEOUT_S", 2.0)
    with TestClient(create_app(settings)) as c:
        assert c.get("/api/health").status_code == 200  # the explorer still serves
        r = c.post("/api/jobs", json=instant_spec())
        assert r.status_code == 503 and "Dask scheduler" in r.json()["detail"]


def test_point_timeout_fails_the_job_keeps_the_rest(job_env, monkeypatch):
    with TestClient(create_app(job_env.model_copy(update={"point_timeout_s": 1.0}))) as c:
        # a point of many seconds on any machine (precise, the paper's strip, just above its
        # lower bound) and an instant one
        spec = {**LONG, "base": {"L": 200, "W": 1600, "a0": 400}, "values": [0.06, 0.5]}
        jid = c.post("/api/jobs", json=spec).json()["id"]
        job = wait_job(c, jid, timeout=30)
        assert job["status"] == "failed" and "1 of 2 points failed" in job["error"]
        slow, instant = job["points"]
        assert slow["status"] == "failed" and slow["error"].startswith("timeout")
        assert instant["status"] == "done"
        # resubmitting retries the failed point (here: fails again), keeps the done one
        again = c.post("/api/jobs", json=spec)
        assert again.status_code == 201 and again.json()["id"] == jid
        job = wait_job(c, jid, timeout=30)
        assert job["status"] == "failed" and job["points"][1]["attempts"] == 1


#: a fresh server process without the warm-up: what it says before and after its first run
COLD_SERVER = """
import json, sys
from fastapi.testclient import TestClient
from crackscope.api.app import create_app
from crackscope.api.settings import Settings
with TestClient(create_app(Settings(warmup=False, db_path=sys.argv[1]))) as c:
    before = [c.get("/api/health").json()["kernels_loaded"], c.get("/api/jobs").json()["kernels_loaded"]]
    from crackscope.live import warm_up
    warm_up()  # what a first live run does: compile or load the kernels
    after = [c.get("/api/health").json()["kernels_loaded"], c.get("/api/jobs").json()["kernels_loaded"]]
print(json.dumps([before, after]))
"""


def test_the_server_says_whether_its_kernels_are_loaded(tmp_path):
    """The jobs panel's 'compiles its kernels' hint rests on this: false only in a server
    that has not yet compiled or loaded them."""
    import json
    import os
    import subprocess
    import sys

    out = subprocess.run([sys.executable, "-c", COLD_SERVER, str(tmp_path / "j.db")], check=True,
                         capture_output=True, text=True, timeout=300, env=os.environ.copy())
    assert json.loads(out.stdout.strip().splitlines()[-1]) == [[False, False], [True, True]]
