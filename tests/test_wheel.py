"""The wheel a user installs serves the explorer: ``pip wheel .`` is built, installed into
a fresh virtual environment outside the checkout, and ``crackscope serve`` started from
there answers the page, its scripts, plotly.js and a live frame over the WebSocket.

The fresh environment finds the dependencies (not crackscope) in this test's environment
through a path file, so nothing is downloaded; the installed package has its own numba
cache (a new source path), so the server compiles its kernels: marked slow."""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import time
import zipfile
from pathlib import Path

import httpx
import pytest
from websockets.sync.client import connect

from jobhelpers import REPO, free_port, stop_group, wait_http

pytestmark = [pytest.mark.slow, pytest.mark.timeout(1200)]

#: what the page needs, as served paths
PAGE_FILES = ("/", "/src/main.js", "/src/socket.js", "/styles.css", "/vendor/plotly.min.js")


def build_wheel(out: Path) -> Path:
    """``pip wheel . --no-deps``, with this environment's setuptools when it has one (no
    download of a build environment)."""
    source = out / "source"  # a copy: setuptools leaves its build/ folder in the tree
    shutil.copytree(REPO, source, ignore=shutil.ignore_patterns(
        ".venv", ".git", "build", "*.egg-info", "__pycache__", ".crackscope", "artifacts"))
    isolation = ["--no-build-isolation"] if importlib.util.find_spec("setuptools") else []
    subprocess.run([sys.executable, "-m", "pip", "wheel", str(source), "--no-deps", "-q",
                    "-w", str(out), *isolation], check=True, cwd=out, timeout=600)
    (wheel,) = out.glob("crackscope-*.whl")
    return wheel


def fresh_venv(where: Path, wheel: Path) -> Path:
    """A venv at ``where`` holding the wheel's crackscope; its dependencies resolve to
    this interpreter's site-packages (appended to its path, after its own)."""
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(where)], check=True,
                   timeout=120)
    py = where / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    Path(site, "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps",
                    "-q", str(wheel)], check=True, timeout=600)
    return where / "bin"


def test_the_wheel_holds_the_page_and_its_markers(tmp_path):
    wheel = build_wheel(tmp_path)
    names = set(zipfile.ZipFile(wheel).namelist())
    assert {"crackscope/frontend/index.html", "crackscope/frontend/styles.css",
            "crackscope/frontend/src/main.js", "crackscope/frontend/src/render/network.js",
            "crackscope/py.typed", "crackscope/scenes/fast-sharp.json"} <= names


def test_an_installed_wheel_serves_the_page_and_a_live_frame(tmp_path):
    t0 = time.monotonic()
    bin_dir = fresh_venv(tmp_path / "venv", build_wheel(tmp_path))
    installed = time.monotonic() - t0
    where = subprocess.run([str(bin_dir / "python"), "-c",
                            "import crackscope, crackscope.settings as s; "
                            "print(crackscope.__file__); print(s.Settings().frontend_dir)"],
                           check=True, capture_output=True, text=True, cwd=tmp_path,
                           env={k: v for k, v in os.environ.items() if k != "PYTHONPATH"})
    package, front = where.stdout.split()
    assert package.startswith(str(tmp_path / "venv")) and front.startswith(str(tmp_path / "venv"))
    port = free_port()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("CRACKSCOPE_", "PYTHONPATH"))}
    env.update(NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"), CRACKSCOPE_WORKERS="1",
               CRACKSCOPE_DB_PATH=str(tmp_path / "store.db"))
    log = tmp_path / "serve.log"
    proc = subprocess.Popen([str(bin_dir / "crackscope"), "serve", "--port", str(port)],
                            cwd=tmp_path, env=env, stdout=open(log, "ab"),
                            stderr=subprocess.STDOUT, start_new_session=True)
    try:
        url = f"http://127.0.0.1:{port}"
        wait_http(url + "/api/health", proc, timeout=120)
        paged = time.monotonic() - t0
        for path in PAGE_FILES:
            r = httpx.get(url + path, timeout=30)
            assert r.status_code == 200 and r.content, (path, r.status_code)
        assert "<canvas" in httpx.get(url + "/").text
        frame = first_frame(f"ws://127.0.0.1:{port}/ws/live")
        print(f"\nwheel built and installed in {installed:.1f} s, page at {paged:.1f} s, "
              f"first frame at {time.monotonic() - t0:.1f} s (kernels compiled)")
        assert frame[:4] == b"CSF1"
    finally:
        stop_group(proc)
        proc.wait(10)


def first_frame(ws_url: str) -> bytes:
    """The first binary frame of a small live run (waits while the kernels compile)."""
    with connect(ws_url, max_size=1 << 24, open_timeout=60) as ws:
        hello = json.loads(ws.recv(timeout=60))
        assert hello["type"] == "hello"
        ws.send(json.dumps({"type": "start", "params": {"L": 20, "W": 120, "a0": 30, "eps0": 0.2},
                            "viewport": {"width": 240, "height": 120}}))
        deadline = time.monotonic() + 900  # a first compile on a loaded machine
        while time.monotonic() < deadline:
            msg = ws.recv(timeout=deadline - time.monotonic())
            if isinstance(msg, bytes):
                return msg
        raise AssertionError("no frame")
