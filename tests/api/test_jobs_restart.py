"""Kill the real server with SIGKILL mid-sweep, start it again on the same SQLite file:
the job finishes, every point exactly once, the finished ones not recomputed."""

from __future__ import annotations

import signal
import sqlite3
import sys

import httpx
import pytest

from jobhelpers import free_port, start_group, stop_group, tiny_spec, wait_http, wait_job

pytestmark = pytest.mark.timeout(180)

#: three points of a few seconds each (full strip, precise accuracy; 1 worker: one at a time)
SPEC = tiny_spec([0.18, 0.2, 0.21], accuracy="precise", L=40, W=400, a0=40)


def server(db, port, log):
    env = {"CRACKSCOPE_DB_PATH": str(db), "CRACKSCOPE_PORT": str(port),
           "CRACKSCOPE_HOST": "127.0.0.1", "CRACKSCOPE_WORKERS": "1",
           "CRACKSCOPE_WARMUP": "false"}
    proc = start_group([sys.executable, "-m", "crackscope.api.server"], env, log)
    wait_http(f"http://127.0.0.1:{port}/api/health", proc)
    return proc


def points(db):
    con = sqlite3.connect(db)
    con.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in con.execute(
            "SELECT jp.idx, p.key, p.result IS NOT NULL AS done, p.attempts, p.computations, "
            "p.computed_at FROM job_points jp JOIN points p ON p.key = jp.point_key "
            "ORDER BY jp.idx")]
    finally:
        con.close()


def test_sigkill_mid_sweep_then_resume(tmp_path):
    db, log = tmp_path / "jobs.db", tmp_path / "server.log"
    port = free_port()
    base = f"http://127.0.0.1:{port}"
    proc = server(db, port, log)
    try:
        with httpx.Client(base_url=base, timeout=10) as c:
            assert c.get("/api/health").json()["jobs"] is True
            r = c.post("/api/jobs", json=SPEC)
            assert r.status_code == 201, r.text
            jid, token = r.json()["id"], r.json()["token"]
            wait_job(c, jid, timeout=120, until=lambda j: j["progress"]["done"] >= 1)
        proc.send_signal(signal.SIGKILL)  # the server itself, with no chance to clean up
        proc.wait(10)
    finally:
        stop_group(proc, signal.SIGKILL)  # and its pool workers
    before = points(db)
    finished = {p["key"]: p for p in before if p["done"]}
    assert 1 <= len(finished) < 3, f"not killed mid-sweep: {before}"
    con = sqlite3.connect(db)
    assert con.execute("SELECT status FROM jobs").fetchone()[0] == "running"
    con.close()

    proc = server(db, port, log)
    try:
        with httpx.Client(base_url=base, timeout=10,
                          headers={"X-Crackscope-Token": token}) as c:  # still its owner
            done = wait_job(c, jid, timeout=150)
            assert done["status"] == "done", done
            assert [p["status"] for p in done["points"]] == ["done"] * 3
            jobs = c.get("/api/jobs").json()
            assert jobs["total"] == 1
    finally:
        stop_group(proc)
    after = points(db)
    assert len(after) == 3 and len({p["key"] for p in after}) == 3
    for p in after:
        assert p["done"] and p["computations"] == 1  # every point exactly once
    for key, p in finished.items():
        q = next(a for a in after if a["key"] == key)
        assert q["computed_at"] == p["computed_at"] and q["attempts"] == 1  # not recomputed
    # each point left unfinished (the one killed mid-run among them) ran once more
    for p in before:
        if p["key"] not in finished:
            q = next(a for a in after if a["key"] == p["key"])
            assert q["attempts"] == p["attempts"] + 1, (p, q)
