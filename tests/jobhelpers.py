"""Helpers of the sweep-job tests: tiny lattices, real processes, real files."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx

REPO = Path(__file__).resolve().parents[1]
VENV_BIN = Path(sys.executable).parent

#: a strip that runs a point in about a second (preview accuracy)
TINY = {"L": 20, "W": 80, "a0": 20}
#: eps0 values of the tiny strip that propagate (G/G0 from 0.18 to 0.33)
TINY_EPS0 = [0.15, 0.18, 0.2]


def tiny_spec(values=None, accuracy="preview", **base) -> dict:
    return {"base": {**TINY, **base}, "param": "eps0",
            "values": list(values or TINY_EPS0), "accuracy": accuracy}


def instant_spec(values=(0.4, 0.5), **kw) -> dict:
    """eps0 >= eps_c: each point is a real 'instant' result that costs nothing."""
    return tiny_spec(values, **kw)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def as_in_a_terminal() -> None:
    """A child's Ctrl-C as a terminal's foreground job gets it (``preexec_fn``): a test run in
    the background (a CI job) may start with SIGINT ignored, which its children inherit."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start_group(cmd, env=None, log: Path | None = None) -> subprocess.Popen:
    """A process in its own process group (end it with stop_group)."""
    out = open(log, "ab") if log is not None else subprocess.DEVNULL
    return subprocess.Popen(cmd, cwd=REPO, env={**os.environ, **(env or {})}, stdout=out,
                            stderr=subprocess.STDOUT, start_new_session=True)


def stop_group(proc: subprocess.Popen, sig=signal.SIGTERM, timeout: float = 10.0) -> None:
    """End a process started by start_group, with everything in its group."""
    try:
        os.killpg(proc.pid, sig)
    except ProcessLookupError:
        return
    try:
        proc.wait(timeout)
    except subprocess.TimeoutExpired:
        pass
    try:
        os.killpg(proc.pid, signal.SIGKILL)  # what the leader left behind (pool workers)
    except ProcessLookupError:
        pass
    try:
        proc.wait(5)
    except subprocess.TimeoutExpired:
        pass


def wait_http(url: str, proc: subprocess.Popen | None = None, timeout: float = 60.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"server exited with {proc.returncode}")
        try:
            if httpx.get(url, timeout=2.0).status_code == 200:
                return
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    raise RuntimeError(f"{url} did not answer in {timeout} s")


def wait_job(client, job_id: str, timeout: float = 90.0, until=None) -> dict:
    """Poll GET /api/jobs/{id} until it is no longer active (or ``until(job)``)."""
    t0 = time.monotonic()
    while True:
        j = client.get(f"/api/jobs/{job_id}").json()
        if (until(j) if until is not None else j["status"] not in ("queued", "running")):
            return j
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"job {job_id} still {j['status']} after {timeout} s: "
                                 f"{j['progress']}")
        time.sleep(0.1)
