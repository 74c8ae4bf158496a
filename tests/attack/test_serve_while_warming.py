"""A first start after installing compiles the kernels for minutes: the server answers
pages meanwhile, says so, and says when its kernels are ready (a real server process
with a fresh numba cache)."""

from __future__ import annotations

import asyncio
import json

import httpx
import pytest
from websockets.asyncio.client import connect

from attackhelpers import running, wait_until

pytestmark = pytest.mark.slow


async def hello(url: str) -> dict:
    async with connect(url.replace("http", "ws") + "/ws/live") as ws:
        return json.loads(await ws.recv())


def test_pages_open_while_the_kernels_compile(tmp_path):
    env = {"CRACKSCOPE_WARMUP": "1", "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    with running(tmp_path, env) as server:
        page = httpx.get(server.url + "/", timeout=10)
        health = httpx.get(server.url + "/api/health", timeout=10).json()
        assert page.status_code == 200 and "crackscope" in page.text.lower()
        assert health["kernels_loaded"] is False  # still compiling
        assert asyncio.run(hello(server.url))["kernels_ready"] is False
        assert "answering on" in server.text()
        wait_until(lambda: "kernels ready" in server.text(), timeout=600, step=1.0)
        assert httpx.get(server.url + "/api/health", timeout=10).json()["kernels_loaded"] is True
        assert asyncio.run(hello(server.url))["kernels_ready"] is True
