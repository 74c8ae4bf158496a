"""The explorer's first start after installing: ``crackscope serve`` with an empty numba
cache (a fresh NUMBA_CACHE_DIR), and a WebSocket client that opens at once, as the page
does, and asks for the page's default run (the paper's strip at the live accuracy).

Prints the seconds from the server's start to: its health answer, the hello, the first
frame (the first crack on screen) and the server's "kernels ready" line; and the machine's
load average before and after.  ``--cores 0,1`` pins the server to those cores (taskset),
``--runs N`` repeats it, each from its own empty cache.

    python benchmarks/first_start.py [--cores 0,1] [--runs 1] [--keep-cache DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx
from websockets.sync.client import connect

VIEWPORT = {"width": 1494, "height": 605}  # the 1920 x 1080 page's canvas
READY = re.compile(r"kernels ready \(([0-9.]+) s\)")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def first_start(cache: Path, cores: str | None, log: Path) -> dict:
    port = free_port()
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "CRACKSCOPE_WORKERS": "1",
           "CRACKSCOPE_DB_PATH": str(log.parent / "store.db")}
    cmd = [str(Path(sys.executable).parent / "crackscope"), "serve", "--port", str(port)]
    if cores:
        cmd = ["taskset", "-c", cores, *cmd]
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, env=env, stdout=open(log, "wb"), stderr=subprocess.STDOUT,
                            start_new_session=True)
    out: dict = {}
    try:
        url = f"http://127.0.0.1:{port}"
        while True:
            try:
                if httpx.get(url + "/api/health", timeout=2).status_code == 200:
                    break
            except httpx.HTTPError:
                time.sleep(0.05)
        out["health_s"] = time.monotonic() - t0
        with connect(f"ws://127.0.0.1:{port}/ws/live", max_size=1 << 26) as ws:
            hello = json.loads(ws.recv(timeout=60))
            out["hello_s"] = time.monotonic() - t0
            ws.send(json.dumps({"type": "start", "params": hello.get("defaults") or {},
                                "viewport": VIEWPORT}))
            while not isinstance(ws.recv(timeout=1800), bytes):
                pass
            out["first_frame_s"] = time.monotonic() - t0
        deadline = time.monotonic() + 1800
        while time.monotonic() < deadline and not READY.search(log.read_text(errors="replace")):
            time.sleep(0.2)
        found = READY.search(log.read_text(errors="replace"))
        out["kernels_ready_s"] = float(found.group(1)) if found else None
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(30)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cores", default=None, help="taskset core list for the server, e.g. 0,1")
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--keep-cache", type=Path, default=None,
                    help="fill this folder as the cache instead of a temporary one")
    args = ap.parse_args()
    for i in range(args.runs):
        folder = Path(tempfile.mkdtemp(prefix="crackscope-first-start-"))
        cache = args.keep_cache or folder / "numba-cache"
        load0 = os.getloadavg()[0]
        try:
            r = first_start(cache, args.cores, folder / "serve.log")
        finally:
            shutil.rmtree(folder, ignore_errors=True)
        r.update(load_before=round(load0, 2), load_after=round(os.getloadavg()[0], 2),
                 cores=args.cores or f"all {os.cpu_count()}")
        print(json.dumps({k: round(v, 2) if isinstance(v, float) else v for k, v in r.items()}),
              flush=True)


if __name__ == "__main__":
    main()
