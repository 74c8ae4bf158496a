"""Helpers of the attack suite: real server processes on loopback, their process trees."""

from __future__ import annotations

import os
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import psutil

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from asynchelpers import run_async  # noqa: E402
from jobhelpers import (REPO, TINY, VENV_BIN, free_port, start_group,  # noqa: E402
                        stop_group, tiny_spec, wait_http, wait_job)

__all__ = ["REPO", "TINY", "VENV_BIN", "Server", "free_port", "run_async", "running", "rss_mb",
           "start_group", "stop_group", "tiny_spec", "wait_http", "wait_job", "tree"]

PYTHON = sys.executable


class Server:
    """``python -m crackscope.api.server`` in its own process group, with its log."""

    def __init__(self, tmp: Path, env: dict | None = None, name: str = "server"):
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.log = tmp / f"{name}.log"
        base = {"CRACKSCOPE_HOST": "127.0.0.1", "CRACKSCOPE_PORT": str(self.port),
                "CRACKSCOPE_DB_PATH": str(tmp / "jobs.db"), "CRACKSCOPE_WARMUP": "0",
                "CRACKSCOPE_WORKERS": "1", "PYTHONPATH": str(REPO / "backend")}
        self.env = {**base, **(env or {})}
        self.proc = start_group([PYTHON, "-m", "crackscope.api.server"], self.env, self.log)

    def wait(self, timeout: float = 60.0) -> "Server":
        wait_http(self.url + "/api/health", self.proc, timeout)
        return self

    def text(self) -> str:
        return self.log.read_text(errors="replace") if self.log.exists() else ""

    def stop(self) -> None:
        stop_group(self.proc)


@contextmanager
def running(tmp: Path, env: dict | None = None, name: str = "server"):
    s = Server(tmp, env, name)
    try:
        yield s.wait()
    finally:
        s.stop()


def tree(pid: int) -> list[psutil.Process]:
    """The process and all its descendants."""
    try:
        p = psutil.Process(pid)
        return [p, *p.children(recursive=True)]
    except psutil.NoSuchProcess:
        return []


def alive(procs) -> list[psutil.Process]:
    out = []
    for p in procs:
        try:
            if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:
                out.append(p)
        except psutil.NoSuchProcess:
            pass
    return out


def rss_mb(pid: int) -> float:
    return psutil.Process(pid).memory_info().rss / 2**20


def wait_until(cond, timeout: float, step: float = 0.05) -> float:
    """Seconds until cond() held; raises AssertionError after timeout."""
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"not within {timeout} s")
        time.sleep(step)
    return time.monotonic() - t0


os.environ.setdefault("PYTHONUNBUFFERED", "1")
