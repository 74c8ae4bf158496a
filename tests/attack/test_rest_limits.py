"""Attack: huge bodies, echoing 422s, and one client filling the whole job queue."""

from __future__ import annotations

import httpx
from attackhelpers import rss_mb, running, tiny_spec

LIMIT = 64 * 1024


def test_oversize_body_is_refused_with_413_before_it_is_read(tmp_path):
    with running(tmp_path, {"CRACKSCOPE_MAX_BODY_BYTES": str(LIMIT)}) as srv:
        before = rss_mb(srv.proc.pid)
        big = b'{"name": "' + b"x" * (50 * 2**20) + b'"}'  # 50 MiB, Content-Length given
        r = httpx.post(srv.url + "/api/jobs", content=big,
                       headers={"content-type": "application/json"}, timeout=60)
        assert r.status_code == 413 and str(LIMIT) in r.json()["detail"]

        def chunks():  # no Content-Length: counted as it streams, stopped at the limit
            for _ in range(800):
                yield b" " * 65536

        try:
            r = httpx.post(srv.url + "/api/jobs", content=chunks(),
                           headers={"content-type": "application/json"}, timeout=60)
            assert r.status_code == 413
        except httpx.HTTPError:
            pass  # the server may close the socket while the client still sends
        grown = rss_mb(srv.proc.pid) - before
        assert grown < 40, f"server grew {grown:.0f} MiB"
        assert httpx.get(srv.url + "/api/health").status_code == 200


def test_422_quotes_only_an_excerpt(tmp_path):
    with running(tmp_path, {"CRACKSCOPE_MAX_BODY_BYTES": str(2**20)}) as srv:
        spec = tiny_spec()
        spec["name"] = "n" * 900_000  # over max_length 200: 422 on 'name'
        r = httpx.post(srv.url + "/api/jobs", json=spec, timeout=30)
        assert r.status_code == 422
        assert r.json()["detail"][0]["loc"] == ["body", "name"]
        assert len(r.content) < 2000, f"{len(r.content)} bytes of reply"
        r = httpx.post(srv.url + "/api/jobs", json={"values": ["v" * 500_000]}, timeout=30)
        assert r.status_code == 422 and len(r.content) < 4000


def test_per_client_cap_on_unfinished_jobs(tmp_path):
    env = {"CRACKSCOPE_MAX_JOBS_PER_CLIENT": "2", "CRACKSCOPE_MAX_QUEUED_JOBS": "32"}
    with running(tmp_path, env) as srv:
        c = httpx.Client(base_url=srv.url, timeout=30)
        slow = lambda i: tiny_spec([0.13 + 0.001 * i], accuracy="standard")  # noqa: E731
        mine = {"X-Crackscope-Client": "alice-browser-1"}
        assert [c.post("/api/jobs", json=slow(i), headers=mine).status_code
                for i in range(3)] == [201, 201, 429]
        r = c.post("/api/jobs", json=slow(3), headers=mine)
        assert r.status_code == 429 and "alice" in r.json()["detail"]
        assert r.headers["Retry-After"]
        # another client (a cookie id), and a client known only by its address, still get in
        cookie = {"Cookie": "crackscope_client=bob-browser-1"}
        assert c.post("/api/jobs", json=slow(4), headers=cookie).status_code == 201
        assert c.post("/api/jobs", json=slow(5)).status_code == 201
