"""A first start after installing compiles the kernels for minutes: the server answers
pages meanwhile, says so (and every half minute in its log), a page that starts and leaves
meanwhile holds no live slot, and it says when its kernels are ready (a real server process
with a fresh numba cache)."""

from __future__ import annotations

import asyncio
import json

import httpx
import pytest
from websockets.asyncio.client import connect

from attackhelpers import run_async, running, wait_until

pytestmark = pytest.mark.slow


async def hello(url: str) -> dict:
    async with connect(url.replace("http", "ws") + "/ws/live") as ws:
        return json.loads(await ws.recv())


async def start_and_leave(url: str) -> None:
    async with connect(url.replace("http", "ws") + "/ws/live") as ws:
        await ws.recv()
        await ws.send(json.dumps({"type": "start", "params": {"L": 20, "W": 80, "a0": 20}}))
        await asyncio.sleep(1.0)


def live_active(url: str) -> int:
    return httpx.get(url + "/api/health", timeout=10).json()["live"]["active"]


def test_pages_open_while_the_kernels_compile(tmp_path):
    env = {"CRACKSCOPE_WARMUP": "1", "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    with running(tmp_path, env) as server:
        page = httpx.get(server.url + "/", timeout=10)
        health = httpx.get(server.url + "/api/health", timeout=10).json()
        assert page.status_code == 200 and "crackscope" in page.text.lower()
        assert health["kernels_loaded"] is False  # still compiling
        assert run_async(hello(server.url))["kernels_ready"] is False
        assert "answering on" in server.text()
        run_async(start_and_leave(server.url))
        wait_until(lambda: live_active(server.url) == 0, timeout=5)  # its slot came back
        assert httpx.get(server.url + "/api/health", timeout=10).json()["kernels_loaded"] is False
        wait_until(lambda: "kernels still compiling" in server.text(), timeout=60, step=1.0)
        wait_until(lambda: "kernels ready" in server.text(), timeout=600, step=1.0)
        assert httpx.get(server.url + "/api/health", timeout=10).json()["kernels_loaded"] is True
        assert run_async(hello(server.url))["kernels_ready"] is True
