"""Attack: clients that flood answered messages without reading, then close or reset once
the server stops reading.  Every task their connections started must end within 1 s of the
last one leaving, and the server must answer at once.  A real server process; raw sockets
from several loopback addresses (``rawws``)."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import httpx
import psutil
import pytest
from attackhelpers import running, wait_until
from rawws import ANSWERED, flood_until_stalled, reset, upgrade

pytestmark = pytest.mark.timeout(240)

CLIENTS = 60
WAVE = 20


def flood_then_leave(port: int, i: int) -> tuple[bytes, int]:
    s, status = upgrade(port, source=f"127.0.0.{2 + i % 6}")
    if b"101" not in status:
        s.close()
        return status, 0
    blob = b"".join(ANSWERED[(i + k) % len(ANSWERED)] for k in range(64)) * 64
    sent = flood_until_stalled(s, blob)
    if i % 2:
        reset(s)  # a TCP reset
    else:
        s.close()  # a plain close (FIN), no close frame
    return status, sent


def live_figures(url: str) -> tuple[int, dict]:
    r = httpx.get(url + "/api/health", timeout=5)
    return r.status_code, (r.json() if r.status_code == 200 else {})


def test_flood_then_disconnect_leaves_no_task_behind(tmp_path):
    """60 clients in 3 waves, from 6 addresses: each floods empty texts, pings before
    ``start``, binary and bad JSON until the server stops reading, then leaves (half reset,
    half closed).  With a cap of 32 connections, wedged handlers that outlive their sockets
    keep every later request at 503."""
    env = {"CRACKSCOPE_MAX_CONNECTIONS": "32", "CRACKSCOPE_MAX_LIVE": "2"}
    with running(tmp_path, env) as srv:
        base_tasks = live_figures(srv.url)[1].get("tasks")  # None before health showed it
        results = []
        with ThreadPoolExecutor(WAVE) as pool:
            for wave in range(CLIENTS // WAVE):
                ids = range(wave * WAVE, (wave + 1) * WAVE)
                results += list(pool.map(lambda i: flood_then_leave(srv.port, i), ids))
        left_at = time.monotonic()
        upgraded = sum(b"101" in st for st, _ in results)
        seen = []

        def settled():
            status, h = live_figures(srv.url)
            seen.append((round(time.monotonic() - left_at, 2), status,
                         h.get("live", {}).get("connection_tasks")))
            return status == 200 and h["live"].get("connection_tasks", -1) == 0
        try:
            after = wait_until(settled, 10, step=0.05)
        finally:
            print(f"{upgraded} of {CLIENTS} upgraded, {sum(n for _, n in results) >> 20} MiB "
                  f"written; health after the last left (s, status, connection tasks): "
                  f"{seen[:3]} ... {seen[-1]}")
        status, h = live_figures(srv.url)
        cpu = psutil.Process(srv.proc.pid).cpu_percent(interval=1.0)
        print(f"0 connection tasks {after:.2f} s after the last client left; "
              f"{h['tasks']} asyncio tasks (at start {base_tasks}); server CPU {cpu:.0f} % "
              f"idle")
        assert upgraded >= CLIENTS // 2
        assert after <= 1.0  # the requirement: every task ends within 1 s
        assert h["live"]["connection_tasks"] == 0 and h["connections"]["open"] <= 1
        assert h["tasks"] <= base_tasks + 1
        wait_until(lambda: live_figures(srv.url)[1]["live"]["threads"] == 0, 10)
