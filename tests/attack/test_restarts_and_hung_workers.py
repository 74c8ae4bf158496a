"""Attack: ordinary restarts of the server (SIGTERM: Ctrl-C; SIGKILL) while points run,
and a worker that hangs (SIGSTOP) under a point timeout or a cancel.

Required: an interrupted dispatch is no failed attempt (every point done exactly once,
the job ``done``); the server, not the worker, enforces the timeout and the cancel,
killing and replacing the worker so that its slot frees at once."""

from __future__ import annotations

import os
import signal
import sqlite3
import time

import httpx
import psutil
import pytest
from attackhelpers import Server, running, tiny_spec, wait_job, wait_until

#: points of a second or two each on one worker, on the paper's strip: long enough to be
#: caught mid-computation (progress is reported every 0.2 s) on a fast machine too
SWEEP = tiny_spec([0.15 + 0.004 * i for i in range(12)], accuracy="standard",
                  L=200, W=1600, a0=400)
#: one point that runs for minutes
ENDLESS = tiny_spec([0.06], accuracy="precise", L=100, W=800, a0=100)


def computing(c, jid) -> bool:
    j = c.get(f"/api/jobs/{jid}").json()
    return any((p.get("progress") or 0) > 0 for p in j["points"] if p["status"] == "running")


def point_rows(db) -> list[dict]:
    con = sqlite3.connect(db)
    con.row_factory = sqlite3.Row
    try:
        return [dict(r) for r in con.execute(
            "SELECT jp.idx, jp.error, p.result IS NOT NULL AS done, p.computations, "
            "p.attempts FROM job_points jp JOIN points p ON p.key = jp.point_key")]
    finally:
        con.close()


@pytest.mark.slow
@pytest.mark.timeout(900)
def test_ten_restarts_mid_point_fail_nothing(tmp_path):
    kills = [signal.SIGKILL, signal.SIGTERM] * 4 + [signal.SIGKILL] * 2  # 6 and 4
    srv = Server(tmp_path).wait()
    try:
        c = httpx.Client(base_url=srv.url, timeout=30)
        jid = c.post("/api/jobs", json=SWEEP).json()["id"]
        interrupted = 0
        for n, sig in enumerate(kills):
            wait_until(lambda: computing(c, jid), 180, 0.05)  # a point is mid-computation
            interrupted += 1
            os.kill(srv.proc.pid, sig)  # the server alone: its workers must follow
            srv.proc.wait(30)
            srv.stop()  # (its group: nothing may be left; nothing should be)
            srv = Server(tmp_path, name=f"server-{n}").wait()
            c = httpx.Client(base_url=srv.url, timeout=30)
        job = wait_job(c, jid, 600)
    finally:
        srv.stop()
    rows = point_rows(tmp_path / "jobs.db")
    print(f"{interrupted} restarts mid-point; dispatches per point: "
          f"{sorted(r['attempts'] for r in rows)}")
    assert job["status"] == "done", job
    assert len(rows) == 12 and all(r["done"] and r["computations"] == 1 and r["error"] is None
                                   for r in rows), rows


def worker_of(server_pid: int) -> psutil.Process:
    """The pool worker running a point (the forkserver's busy child)."""
    def busy():
        kids = [k for k in psutil.Process(server_pid).children(recursive=True)
                if "forkserver" in " ".join(k.cmdline())]
        workers = [k for k in kids if k.ppid() != server_pid]
        return max(workers, key=lambda w: sum(w.cpu_times()[:2])) if workers else None
    wait_until(lambda: busy() is not None, 60)
    return busy()


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_a_stopped_worker_is_ended_at_the_point_timeout(tmp_path):
    limit = 20.0  # a fresh worker loads its kernels first (seconds, on a loaded machine)
    with running(tmp_path, {"CRACKSCOPE_POINT_TIMEOUT_S": str(limit)}) as srv:
        c = httpx.Client(base_url=srv.url, timeout=30)
        hung = c.post("/api/jobs", json=ENDLESS).json()["id"]
        wait_until(lambda: computing(c, hung), 120, 0.05)
        worker = worker_of(srv.proc.pid)
        worker.send_signal(signal.SIGSTOP)
        t0 = time.monotonic()
        nxt = c.post("/api/jobs", json=tiny_spec([0.2])).json()["id"]
        job = wait_job(c, hung, limit + 30)
        freed = time.monotonic() - t0
        assert job["status"] == "failed" and job["points"][0]["error"].startswith("timeout")
        assert not worker.is_running() or worker.status() == psutil.STATUS_ZOMBIE
        assert wait_job(c, nxt, 120)["status"] == "done"  # the slot runs the next job
    print(f"stopped worker ended {freed:.1f} s after SIGSTOP (timeout {limit:g} s)")


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_cancel_of_a_stopped_worker_frees_its_slot(tmp_path):
    with running(tmp_path) as srv:
        c = httpx.Client(base_url=srv.url, timeout=30)
        hung = c.post("/api/jobs", json=ENDLESS).json()["id"]
        wait_until(lambda: computing(c, hung), 120, 0.05)
        worker = worker_of(srv.proc.pid)
        worker.send_signal(signal.SIGSTOP)
        nxt = c.post("/api/jobs", json=tiny_spec([0.2])).json()["id"]
        t0 = time.monotonic()
        assert c.delete(f"/api/jobs/{hung}").status_code == 200
        wait_until(lambda: c.get(f"/api/jobs/{hung}").json()["progress"]["running"] == 0, 10)
        freed = time.monotonic() - t0
        assert not worker.is_running() or worker.status() == psutil.STATUS_ZOMBIE
        assert wait_job(c, nxt, 120)["status"] == "done"
        assert c.get(f"/api/jobs/{hung}").json()["points"][0]["status"] == "pending"
    print(f"cancel of a stopped worker freed its slot in {freed:.2f} s")
    assert freed < 5.0
