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
    """A client is its issued token, capped at MAX_JOBS_PER_CLIENT; ids and tokens are free
    to mint, so the address is capped too (MAX_JOBS_PER_ADDRESS): fresh ids or no token at
    every submit do not take the queue, and another address still gets in."""
    env = {"CRACKSCOPE_MAX_JOBS_PER_CLIENT": "2", "CRACKSCOPE_MAX_JOBS_PER_ADDRESS": "4",
           "CRACKSCOPE_MAX_QUEUED_JOBS": "32"}
    with running(tmp_path, env) as srv:
        c = httpx.Client(base_url=srv.url, timeout=30)
        slow = lambda i: tiny_spec([0.13 + 0.001 * i], accuracy="standard")  # noqa: E731
        first = c.post("/api/jobs", json=slow(0))
        assert first.status_code == 201
        mine = {"X-Crackscope-Token": first.json()["token"]}
        c.cookies.clear()
        codes = [c.post("/api/jobs", json=slow(i), headers=mine).status_code
                 for i in (1, 2)]
        assert codes == [201, 429]
        r = c.post("/api/jobs", json=slow(2), headers=mine)
        assert r.status_code == 429 and "CRACKSCOPE_MAX_JOBS_PER_CLIENT" in r.json()["detail"]
        assert r.headers["Retry-After"]
        # fresh ids and fresh tokens from the same address: two more, then the address is full
        fresh = []
        for i in range(3, 9):
            c.cookies.clear()
            fresh.append(c.post("/api/jobs", json=slow(i), headers={
                "X-Crackscope-Client": f"fresh-id-{i:04d}"}).status_code)
        assert fresh == [201, 201, 429, 429, 429, 429], fresh
        assert "CRACKSCOPE_MAX_JOBS_PER_ADDRESS" in c.post(
            "/api/jobs", json=slow(9)).json()["detail"]
        other = httpx.Client(base_url=srv.url, timeout=30,
                             transport=httpx.HTTPTransport(local_address="127.0.0.2"))
        assert other.post("/api/jobs", json=slow(10)).status_code == 201
