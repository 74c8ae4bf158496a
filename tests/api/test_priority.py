"""The server yields the CPU to a browser on the same machine (Linux autogroup scheduling):
started by scripts/serve.sh it leads a session of its own, lowered to CRACKSCOPE_SESSION_NICE,
and stops on Ctrl-C; started in a terminal's session it leaves that session alone.  Real server
processes."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

from crackscope.api.priority import session_nice
from jobhelpers import REPO, as_in_a_terminal, free_port

pytestmark = pytest.mark.skipif(session_nice() is None,
                                reason="this kernel has no autogroup scheduling to yield in")


def wait_for_line(log: Path, start: str, timeout: float = 120.0) -> str:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        for line in log.read_text().splitlines():
            if start in line:
                return line
        time.sleep(0.1)
    raise AssertionError(f"no line starting {start!r} in the log:\n{log.read_text()}")


def wait_answering(url: str, timeout: float = 60.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        try:
            if httpx.get(url + "/api/health", timeout=2).status_code == 200:
                return
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    raise AssertionError(f"{url} never answered")


def children(pid: int) -> list[int]:
    out = subprocess.run(["pgrep", "-P", str(pid)], capture_output=True, text=True).stdout
    return [int(x) for x in out.split()]


def test_serve_script_gives_the_server_a_lowered_session_of_its_own_and_stops_on_ctrl_c(tmp_path):
    ours = session_nice()
    port, log = free_port(), tmp_path / "serve.log"
    env = {"CRACKSCOPE_DB_PATH": str(tmp_path / "c.db")}
    with open(log, "wb") as out:
        script = subprocess.Popen(["bash", "scripts/serve.sh", "--port", str(port)], cwd=REPO,
                                  env={**os.environ, **env}, stdout=out,
                                  stderr=subprocess.STDOUT, preexec_fn=as_in_a_terminal)
    try:
        wait_answering(f"http://127.0.0.1:{port}")
        line = wait_for_line(log, "CPU:")
        nice = 10  # scripts/serve.sh's own default
        assert f"session runs at nice {nice}" in line
        (server,) = children(script.pid)
        assert session_nice(server) == nice
        assert session_nice() == ours  # the caller's session (this terminal) is untouched
        script.send_signal(signal.SIGINT)
        assert script.wait(20) == 0, log.read_text()
        assert not Path(f"/proc/{server}").exists()
    finally:
        if script.poll() is None:
            left = children(script.pid)  # before the script goes, while they are still its own
            script.kill()
            for pid in left:
                subprocess.run(["kill", "-9", str(pid)])


def test_a_server_in_the_callers_session_leaves_that_session_alone(tmp_path):
    ours = session_nice()
    port, log = free_port(), tmp_path / "serve.log"
    env = {**os.environ, "CRACKSCOPE_DB_PATH": str(tmp_path / "c.db"),
           "CRACKSCOPE_PORT": str(port), "CRACKSCOPE_SESSION_NICE": "10"}
    with open(log, "wb") as out:
        server = subprocess.Popen([sys.executable, "-m", "crackscope.api.server"], cwd=REPO,
                                  env=env, stdout=out, stderr=subprocess.STDOUT)
    try:
        wait_answering(f"http://127.0.0.1:{port}")
        assert "shares this terminal's session" in wait_for_line(log, "CPU:")
        assert session_nice(server.pid) == ours == session_nice()
    finally:
        server.terminate()
        server.wait(20)
