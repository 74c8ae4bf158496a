"""Attack: unusable databases, two servers on one database, SIGKILL of the server, and
cancelling a point on a large lattice."""

from __future__ import annotations

import os
import signal
import sqlite3
import time

import httpx
import pytest
from attackhelpers import alive, running, tiny_spec, tree, wait_job, wait_until

#: a tall strip: from the paper's homogeneous start a point runs for tens of seconds here
#: (from the standard preset's own steady start it would be done in about four)
LONG = {"L": 200, "W": 1600, "a0": 400}
#: the largest moving window the default bead limit lets `preview` allocate at eps0 = 0.2
LARGE = {"L": 1800, "W": 2900, "a0": 400}  # 3228 x 1801 beads


def _corrupt(kind: str, tmp) -> str:
    path = tmp / "jobs.db"
    if kind == "garbage":
        path.write_bytes(os.urandom(8192))
    elif kind == "truncated":
        db = sqlite3.connect(path)
        db.execute("CREATE TABLE filler (x BLOB)")
        db.executemany("INSERT INTO filler VALUES (?)", [(os.urandom(4000),)] * 50)
        db.commit()
        db.close()
        data = path.read_bytes()
        path.write_bytes(data[:100] + os.urandom(len(data) // 3))
    elif kind == "directory":
        path.mkdir()
    elif kind == "parent is a file":
        (tmp / "afile").write_text("x")
        path = tmp / "afile" / "jobs.db"
    elif kind == "read-only file system":
        path = "/proc/crackscope-attack/jobs.db"
    return str(path)


def long_spec(values) -> dict:
    return {**tiny_spec(values, accuracy="standard", **LONG), "start": "homogeneous"}


@pytest.mark.parametrize("kind", ["garbage", "truncated", "directory", "parent is a file",
                                  "read-only file system"])
def test_unusable_database_leaves_the_explorer_up(kind, tmp_path):
    path = _corrupt(kind, tmp_path)
    with running(tmp_path, {"CRACKSCOPE_DB_PATH": path}) as srv:
        assert httpx.get(srv.url + "/").status_code == 200            # the explorer
        health = httpx.get(srv.url + "/api/health").json()
        assert health["status"] == "ok" and health["jobs_service"]["state"] == "off"
        r = httpx.get(srv.url + "/api/jobs")
        assert r.status_code == 503 and path in r.json()["detail"]
        assert httpx.post(srv.url + "/api/jobs", json=tiny_spec()).status_code == 503
        lines = [ln for ln in srv.text().splitlines() if path in ln]
    assert len(lines) == 1 and "unusable" in lines[0], srv.text()
    assert "Traceback" not in srv.text()


def test_two_servers_one_database(tmp_path):
    env = {"CRACKSCOPE_LEASE_S": "3"}
    with running(tmp_path, env, "a") as a, running(tmp_path, env, "b") as b:
        ha = httpx.get(a.url + "/api/health").json()["jobs_service"]
        hb = httpx.get(b.url + "/api/health").json()["jobs_service"]
        assert ha["state"] == "running" and hb["state"] == "standby"
        assert hb["run_by"] == ha["run_by"]
        assert "stands by" in b.text()
        ca, cb = httpx.Client(base_url=a.url, timeout=30), httpx.Client(base_url=b.url, timeout=30)
        assert hb["read_only"] and not ha["read_only"] and ha["message"] is None
        assert "stands by, read-only" in hb["message"]
        # the standby server is read-only on jobs: a submit and a cancel are 503, saying why
        refused = cb.post("/api/jobs", json=tiny_spec([0.2]))
        assert refused.status_code == 503 and "stands by, read-only" in refused.json()["detail"]
        assert ha["run_by"] in refused.json()["detail"]
        job = ca.post("/api/jobs", json=long_spec([0.2])).json()
        wait_job(ca, job["id"], 60, until=lambda j: j["progress"]["running"] == 1)
        cancel = cb.delete(f"/api/jobs/{job['id']}")
        assert cancel.status_code == 503 and "stands by" in cancel.json()["detail"]
        assert cb.get(f"/api/jobs/{job['id']}").json()["status"] == "running"  # reads work
        assert ca.delete(f"/api/jobs/{job['id']}").status_code == 200
        # the holder dies: the standby server takes the lease over and runs jobs
        os.killpg(a.proc.pid, signal.SIGKILL)
        wait_until(lambda: httpx.get(b.url + "/api/health").json()["jobs_service"]["state"]
                   == "running", 15.0, 0.2)
        assert httpx.get(b.url + "/api/health").json()["jobs_service"]["read_only"] is False
        job = cb.post("/api/jobs", json=tiny_spec([0.18])).json()
        assert wait_job(cb, job["id"], 90)["status"] == "done"


def test_no_orphans_after_sigkill_of_the_server(tmp_path):
    with running(tmp_path, {"CRACKSCOPE_WORKERS": "2"}) as srv:
        c = httpx.Client(base_url=srv.url, timeout=30)
        job = c.post("/api/jobs", json=long_spec([0.2, 0.21])).json()
        wait_job(c, job["id"], 120, until=lambda j: sum(
            (p.get("progress") or 0) > 0 for p in j["points"]) == 2)  # both workers compute
        procs = tree(srv.proc.pid)
        assert len(procs) >= 4  # server, forkserver, resource tracker, 2 workers
        os.kill(srv.proc.pid, signal.SIGKILL)  # the server only, not its group
        gone = wait_until(lambda: not alive(procs[1:]), 10.0, 0.1)
    print(f"{len(procs) - 1} child processes gone {gone:.2f} s after SIGKILL")


def test_cancel_stops_a_large_point_within_a_second(tmp_path):
    with running(tmp_path, {"CRACKSCOPE_WORKERS": "1"}) as srv:
        c = httpx.Client(base_url=srv.url, timeout=30)
        job = c.post("/api/jobs", json=tiny_spec([0.2], accuracy="preview", **LARGE)).json()
        wait_job(c, job["id"], 120, until=lambda j: (j["points"][0].get("progress") or 0) > 0)
        t0 = time.monotonic()  # the point is stepping (its worker started, its lattice allocated)
        assert c.delete(f"/api/jobs/{job['id']}").status_code == 200
        wait_until(lambda: c.get(f"/api/jobs/{job['id']}").json()["progress"]["running"] == 0,
                   10.0, 0.02)
        stopped = time.monotonic() - t0
    print(f"cancel of a 5.8e6-bead point took {stopped:.2f} s")
    assert stopped < 1.0
