"""Attack: more connections than the server admits, idle WebSockets, non-reading flooders,
and requests whose headers (or WebSocket handshakes) never finish.  One cap counts HTTP
and WebSocket connections at accept, with a share per address; headers have a deadline.
A real server process; raw sockets from several loopback addresses (``rawws``)."""

from __future__ import annotations

import socket
import time
from concurrent.futures import ThreadPoolExecutor

import httpx
import pytest
from attackhelpers import rss_mb, running, wait_until
from rawws import flood_until_stalled, frame, open_socket, request, upgrade

pytestmark = pytest.mark.timeout(300)


def health_status(url: str) -> int:
    try:
        return httpx.get(url + "/api/health", timeout=5).status_code
    except httpx.HTTPError:
        return -1


def health(url: str) -> dict:
    return httpx.get(url + "/api/health", timeout=5).json()


def connections(url: str) -> dict | int:
    """The health's connection figures, or the status that came instead."""
    r = httpx.get(url + "/api/health", timeout=5)
    return r.json().get("connections") if r.status_code == 200 else r.status_code


def test_one_address_cannot_take_every_connection(tmp_path):
    """200 idle WebSockets from one address: 16 are admitted (its share), the others get
    503 at accept, and a request from another address is answered meanwhile."""
    env = {"CRACKSCOPE_MAX_CONNECTIONS": "64", "CRACKSCOPE_MAX_CONNECTIONS_PER_ADDRESS": "16"}
    with running(tmp_path, env) as srv:
        held, statuses = [], []
        for _ in range(200):
            s, status = upgrade(srv.port, source="127.0.0.2")
            statuses.append(status)
            held.append(s)
        ok = sum(b" 101 " in st for st in statuses)
        refused = sum(b" 503 " in st for st in statuses)
        other = health_status(srv.url)  # from 127.0.0.1
        print(f"200 WebSockets from one address: {ok} admitted, {refused} refused with 503; "
              f"another address: {other}; open connections {connections(srv.url)}")
        for s in held:
            s.close()
        assert ok == 16 and refused == 184 and other == 200
        wait_until(lambda: health(srv.url)["connections"]["open"] <= 1, 10)


def open_partial(port: int, source: str, path: str) -> socket.socket:
    s = open_socket(port, source)
    s.sendall(request(port, path)[:-4])  # the headers, all but the blank line
    return s


def trickle(socks: list[socket.socket]) -> int:
    """One more header byte on each socket still open; how many are still open."""
    alive = 0
    for s in socks:
        try:
            s.send(b"X")
            s.setblocking(False)
            if s.recv(1) == b"":  # closed by the server
                continue
        except BlockingIOError:
            pass
        except OSError:
            continue
        alive += 1
    return alive


@pytest.mark.parametrize("path", ["/api/health", "/ws/live"], ids=["http", "handshake"])
def test_unfinished_headers_are_closed_at_their_deadline(tmp_path, path):
    """64 connections (the cap) from 8 addresses send headers a byte at a time and never
    finish them.  Without a deadline every other client got 503 for as long as they were
    held; with one they are closed after it and the server answers."""
    env = {"CRACKSCOPE_MAX_CONNECTIONS": "64", "CRACKSCOPE_MAX_CONNECTIONS_PER_ADDRESS": "8",
           "CRACKSCOPE_HEADER_TIMEOUT_S": "2"}
    with running(tmp_path, env) as srv:
        socks = [open_partial(srv.port, f"127.0.0.{2 + i % 8}", path) for i in range(64)]
        t0 = time.monotonic()
        during = health_status(srv.url)
        seen = []

        def served():
            seen.append((round(time.monotonic() - t0, 1), trickle(socks)))
            return health_status(srv.url) == 200 and seen[-1][1] == 0
        try:
            after = wait_until(served, 30, step=0.5)
        finally:
            print(f"64 unfinished {path} requests: health while held {during}; "
                  f"(s, still open): {seen[:2]} ... {seen[-1]}")
            for s in socks:
                s.close()
        print(f"all closed and health 200 {after:.1f} s after they began (deadline 2 s)")
        assert during == 503  # they did fill the cap
        assert after < 30


CAP = 128


@pytest.mark.slow
def test_memory_is_bounded_with_the_connections_full(tmp_path):
    """CAP connections from 8 addresses (their shares fill it): half idle WebSockets,
    half flooding pings and reading nothing; then CAP / 2 more tries, refused at accept.
    docs/limits.md bounds a connection at under 400 KiB (200 MiB for the default 512).
    (Done within uvicorn's keepalive, 20 s + 20 s: these raw clients answer no pings.)"""
    env = {"CRACKSCOPE_MAX_LIVE": "2", "CRACKSCOPE_MAX_CONNECTIONS": str(CAP),
           "CRACKSCOPE_MAX_CONNECTIONS_PER_ADDRESS": str(CAP // 8)}
    with running(tmp_path, env) as srv:
        rss0 = rss_mb(srv.proc.pid)
        blob = frame(b'{"type":"ping"}') * 4096

        def one(i: int):
            s, status = upgrade(srv.port, source=f"127.0.0.{2 + i % 8}")
            if i % 2 and b" 101 " in status:
                flood_until_stalled(s, blob, stall_s=0.3, limit_bytes=2 << 20)
            return s, status

        t0 = time.monotonic()
        with ThreadPoolExecutor(64) as pool:
            held = list(pool.map(one, range(CAP + CAP // 2)))
        took = time.monotonic() - t0
        rss1 = rss_mb(srv.proc.pid)
        full = health_status(srv.url)  # the cap is full: 503 at accept
        held[0][0].close()  # a place for the next request
        time.sleep(0.5)
        h = connections(srv.url)
        admitted = sum(b" 101 " in st for _, st in held)
        refused = sum(b" 503 " in st for _, st in held)
        print(f"{len(held)} tries in {took:.0f} s: {admitted} admitted, {refused} refused; "
              f"server RSS {rss0:.0f} -> {rss1:.0f} MiB ({(rss1 - rss0) * 1024 / max(1, admitted):.0f} "
              f"KiB a connection); health while full {full}, then {h}")
        for s, _ in held:
            s.close()
        assert full == 503 and h["open"] <= CAP and admitted <= CAP and refused >= CAP // 2
        assert (rss1 - rss0) * 1024 / admitted < 400
        wait_until(lambda: health_status(srv.url) == 200
                   and health(srv.url)["live"]["connection_tasks"] == 0, 20)
