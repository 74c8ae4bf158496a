"""Attack: the job store grown without limit, a REST flood of resubmits, a corrupt or full
database, a lone surrogate in a name, and DNS rebinding, each against a real server."""

from __future__ import annotations

import os
import resource
import sqlite3
import time

import httpx
import psutil
import pytest
from attackhelpers import Server, free_port, running, tiny_spec, wait_job, wait_until

#: attack tests run apart from the default suite (pytest -m slow)
pytestmark = pytest.mark.slow

#: fifty points that stop at once (eps0 >= eps_c): a big job that costs nothing to run
BIG = tiny_spec([0.36 + 0.001 * i for i in range(50)])


def store_rows(db) -> tuple[int, int, int]:
    con = sqlite3.connect(db)
    try:
        return tuple(con.execute(f"SELECT COUNT(*) FROM {t}").fetchone()[0]
                     for t in ("jobs", "job_points", "points"))
    finally:
        con.close()


@pytest.mark.slow
@pytest.mark.timeout(600)
def test_history_is_bounded_and_the_list_follows_limit(tmp_path):
    env = {"CRACKSCOPE_JOB_HISTORY": "20", "CRACKSCOPE_WORKERS": "1",
           "CRACKSCOPE_JOB_WRITES_PER_S": "1000"}
    with running(tmp_path, env) as srv:
        c = httpx.Client(base_url=srv.url, timeout=30)
        c.get("/")  # a browser's cookie
        c.post("/api/jobs", json=tiny_spec([0.06], accuracy="precise", L=100, W=800, a0=100))
        t0 = time.monotonic()  # (that one runs on; the others wait behind it)
        for i in range(120):  # submit and cancel, each a new 50-point sweep
            spec = tiny_spec([0.13 + 1e-4 * i + 1e-6 * k for k in range(50)],
                             accuracy="precise", L=40, W=400, a0=40)
            jid = c.post("/api/jobs", json=spec).json()["id"]
            assert c.delete(f"/api/jobs/{jid}").status_code == 200
        cycles = time.monotonic() - t0
        jobs, job_points, points = store_rows(tmp_path / "jobs.db")
        size = sum(os.path.getsize(p) for p in tmp_path.glob("jobs.db*")) / 2**20
        t1 = time.monotonic()
        listed = c.get("/api/jobs", params={"limit": 200}).json()
        list_ms = 1000 * (time.monotonic() - t1)
    print(f"120 submit-and-cancel cycles in {cycles:.1f} s: {jobs} jobs, {job_points} job "
          f"points, {points} points kept, store {size:.1f} MiB; list of 200: {list_ms:.0f} ms")
    assert jobs <= 21 and job_points <= 20 * 50 + 1 and points <= 20 * 50 + 1
    assert listed["total"] == jobs and len(listed["items"]) == jobs


def test_resubmit_flood_is_found_by_hash_and_rate_bound(tmp_path):
    rate, burst = 0.5, 10
    env = {"CRACKSCOPE_JOB_WRITES_PER_S": str(rate), "CRACKSCOPE_JOB_WRITES_BURST": str(burst)}
    with running(tmp_path, env) as srv:
        c = httpx.Client(base_url=srv.url, timeout=30)
        c.get("/")
        first = c.post("/api/jobs", json=BIG)
        assert first.status_code == 201
        codes, t0 = [], time.monotonic()
        for _ in range(40):
            codes.append(c.post("/api/jobs", json=BIG).status_code)
        took = time.monotonic() - t0
        refused = c.post("/api/jobs", json=BIG)
        print(f"40 resubmits: {codes.count(200)} answered 200, {codes.count(429)} 429, "
              f"{1000 * took / 40:.1f} ms each")
        assert set(codes) == {200, 429}
        assert codes.count(200) <= burst - 1 + rate * took + 1  # the bucket, no more
        assert refused.status_code == 429 and "CRACKSCOPE_JOB_WRITES_PER_S" in refused.text
        assert 1 <= int(refused.headers["Retry-After"]) <= 1 / rate
        assert c.get(f"/api/jobs/{first.json()['id']}").status_code == 200  # reads go on
        other = httpx.Client(base_url=srv.url, timeout=30,  # another address gets in
                             transport=httpx.HTTPTransport(local_address="127.0.0.2"))
        assert other.post("/api/jobs", json=BIG).status_code == 201
        time.sleep(1.2 / rate)  # the bucket refills
        assert c.post("/api/jobs", json=BIG).status_code == 200


def test_lone_surrogate_in_a_name_is_422(tmp_path):
    with running(tmp_path) as srv:
        body = b'{"name": "\\ud800", "values": [0.4], "base": {"L": 20, "W": 80, "a0": 20}}'
        r = httpx.post(srv.url + "/api/jobs", content=body,
                       headers={"content-type": "application/json"})
        assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "name"]
        assert "Traceback" not in srv.text()


def test_dns_rebinding_is_refused_on_loopback(tmp_path):
    with running(tmp_path) as srv:
        port = srv.port
        evil = {"Host": f"evil.example:{port}", "Origin": f"http://evil.example:{port}"}
        r = httpx.post(srv.url + "/api/jobs", json=tiny_spec([0.4]), headers=evil)
        assert r.status_code == 400 and "CRACKSCOPE_TRUSTED_HOSTS" in r.json()["detail"]
        for path in ("/", "/api/health", "/api/jobs", "/openapi.json"):
            assert httpx.get(srv.url + path, headers=evil).status_code == 400, path
        for host in (f"localhost:{port}", f"127.0.0.1:{port}", f"app.localhost:{port}"):
            assert httpx.get(srv.url + "/api/health", headers={"Host": host}).status_code == 200
        ws = httpx.get(srv.url + "/ws/live", headers={**evil, "Connection": "Upgrade",
                                                      "Upgrade": "websocket",
                                                      "Sec-WebSocket-Version": "13",
                                                      "Sec-WebSocket-Key": "dGhlIHNhbXBsZQ=="})
        assert ws.status_code in (400, 403)  # the WebSocket upgrade is refused too
    trusted = {"CRACKSCOPE_TRUSTED_HOSTS": '["lab.example"]'}
    with running(tmp_path, trusted, "trusted") as srv:
        ok = httpx.get(srv.url + "/api/health", headers={"Host": f"lab.example:{srv.port}"})
        assert ok.status_code == 200
        assert httpx.get(srv.url + "/", headers={"Host": "evil.example"}).status_code == 400


def _lan_address() -> str | None:
    for addrs in psutil.net_if_addrs().values():
        for a in addrs:
            if a.family.name == "AF_INET" and not a.address.startswith("127."):
                return a.address
    return None


def test_a_classroom_server_on_all_addresses_serves_its_lan_name(tmp_path):
    lan = _lan_address()
    if lan is None:
        pytest.skip("no address but loopback on this machine")
    with running(tmp_path, {"CRACKSCOPE_HOST": "0.0.0.0"}) as srv:
        r = httpx.get(f"http://{lan}:{srv.port}/api/health")
        assert r.status_code == 200  # a student's browser, by the teacher's address
        evil = httpx.get(srv.url + "/api/health", headers={"Host": "evil.example"})
        assert evil.status_code == 400  # the teacher's own loopback side stays guarded


def _corrupt_middle(db) -> None:
    data = bytearray(db.read_bytes())
    page = 4096
    for off in range(2 * page, len(data) - page, 3 * page):
        data[off:off + page] = os.urandom(page)
    db.write_bytes(bytes(data))


def test_corrupt_database_is_503_naming_it_and_one_log_line(tmp_path):
    db = tmp_path / "jobs.db"
    with running(tmp_path, {"CRACKSCOPE_JOB_WRITES_PER_S": "1000"}) as srv:
        c = httpx.Client(base_url=srv.url, timeout=30)
        for i in range(30):
            c.post("/api/jobs", json={**BIG, "values": [v + 1e-5 * i for v in BIG["values"]]})
    con = sqlite3.connect(db)
    con.execute("PRAGMA wal_checkpoint(TRUNCATE)")
    con.close()
    _corrupt_middle(db)
    with running(tmp_path, name="corrupt") as srv:
        for path in ("/api/jobs", "/api/jobs/abc"):
            r = httpx.get(srv.url + path)
            assert r.status_code == 503 and str(db) in r.json()["detail"], r.text
        assert httpx.post(srv.url + "/api/jobs", json=tiny_spec([0.4])).status_code == 503
        assert httpx.get(srv.url + "/").status_code == 200  # the explorer still serves
        time.sleep(3.0)
        log = srv.text()
    assert log.count("Traceback") == 0, log[-3000:]
    assert len([ln for ln in log.splitlines() if "unusable" in ln and str(db) in ln]) == 1


def _fsize(pid: int, limit: int) -> None:
    """The soft limit only: raising it again needs no privilege."""
    psutil.Process(pid).rlimit(psutil.RLIMIT_FSIZE, (limit, resource.RLIM_INFINITY))


class PipedServer(Server):
    """A server whose log goes to a pipe (read by a thread), not to a file it writes."""

    def __init__(self, tmp, env=None):
        import subprocess
        import threading

        from attackhelpers import PYTHON, REPO
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.env = {"CRACKSCOPE_HOST": "127.0.0.1", "CRACKSCOPE_PORT": str(self.port),
                    "CRACKSCOPE_DB_PATH": str(tmp / "jobs.db"), "CRACKSCOPE_WARMUP": "0",
                    "CRACKSCOPE_WORKERS": "1", "PYTHONPATH": str(REPO / "backend"), **(env or {})}
        self.lines: list[str] = []
        self.proc = subprocess.Popen([PYTHON, "-m", "crackscope.api.server"], cwd=REPO,
                                     env={**os.environ, **self.env}, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, start_new_session=True,
                                     text=True, errors="replace")
        threading.Thread(target=lambda: self.lines.extend(self.proc.stdout), daemon=True).start()

    def text(self) -> str:
        return "".join(self.lines)


@pytest.mark.slow
@pytest.mark.timeout(300)
def test_full_disk_is_503_and_a_result_that_could_not_be_saved_is_kept(tmp_path):
    """The server's files may not grow past one byte (RLIMIT_FSIZE: its writes fail as on a
    full disk) while a point runs; its log goes to a pipe, which no such limit stops."""
    srv = PipedServer(tmp_path)
    try:
        srv.wait()
        c = httpx.Client(base_url=srv.url, timeout=30)
        c.get("/")
        jid = c.post("/api/jobs", json=tiny_spec([0.2], accuracy="standard")).json()["id"]
        wait_until(lambda: c.get(f"/api/jobs/{jid}").json()["progress"]["running"] == 1, 120)
        _fsize(srv.proc.pid, 1)  # full from now on
        full = c.post("/api/jobs", json=tiny_spec([0.4]))
        assert full.status_code == 503 and "jobs.db" in full.json()["detail"], full.text
        time.sleep(20.0)  # the point ends meanwhile; its result cannot be written
        assert c.get(f"/api/jobs/{jid}").json()["status"] == "running"
        _fsize(srv.proc.pid, resource.RLIM_INFINITY)  # room again
        job = wait_job(c, jid, 60)
    finally:
        srv.stop()
    log = srv.text()
    print(log[-2000:])
    assert job["status"] == "done"
    p = job["points"][0]
    assert p["attempts"] == 1  # one dispatch: the kept result was saved, not recomputed
    assert log.count("Traceback") <= 2, log[-3000:]
