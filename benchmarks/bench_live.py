"""Live-stream benchmark (not a test): a real uvicorn server and a real WebSocket client.

Measures, at the paper's size (E, eta, eps_c, d, L, W, a0) = (100, 80, 0.35, 1, 200, 1600, 400):

* frames per second delivered to a client that reads as fast as it can;
* the delay from sending ``set_eps0`` to the first frame whose header carries
  the new eps0 (targets: >= 25 frames/s, < 250 ms).

    .venv/bin/python benchmarks/bench_live.py [--seconds 8] [--trials 12]
        [--accuracy preview] [--width 1280 --height 400] [--mode window]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import signal
import statistics
import subprocess
import sys
import time
import urllib.request
from contextlib import contextmanager

import numpy as np
import websockets.asyncio.client as wsc

from crackscope.observers.frames import FRAME_HEADER
from crackscope.api.testing import free_port


@contextmanager
def server_process():
    """``crackscope.api.server.serve`` in its own process (its own GIL), as deployed (its
    frame clock the setting's, or ``CRACKSCOPE_FRAME_RATE`` from the environment)."""
    port = free_port()
    env = {**os.environ, "CRACKSCOPE_MAX_LIVE": "2"}
    proc = subprocess.Popen(
        [sys.executable, "-c", f"from crackscope.api.server import serve; serve('127.0.0.1', {port})"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    try:
        t0 = time.monotonic()
        while True:
            try:
                urllib.request.urlopen(url + "/api/health", timeout=1).read()
                break
            except OSError:
                if proc.poll() is not None or time.monotonic() - t0 > 90:
                    raise RuntimeError("server did not start")
                time.sleep(0.2)
        yield url
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(10)


def header(data: bytes) -> dict:
    h = FRAME_HEADER.unpack_from(data)
    return {"seq": h[1], "eps0": h[3], "gx": h[8], "gy": h[9]}


async def start_run(ws, args) -> None:
    """After ``hello``: start the paper's run at eps0 = 0.2 with the benchmark's viewport."""
    await ws.recv()  # hello
    await ws.send(json.dumps({
        "type": "start", "params": {"eps0": 0.2}, "accuracy": args.accuracy,
        "viewport": {"width": args.width, "height": args.height, "mode": args.mode}}))


async def bench(url: str, args) -> dict:
    uri = url.replace("http", "ws") + "/ws/live"
    async with wsc.connect(uri, max_size=None) as ws:
        await start_run(ws, args)
        # let it get going (and past the first frames)
        t_end = time.perf_counter() + 1.5
        while time.perf_counter() < t_end:
            await ws.recv()
        frames, nbytes, last = 0, 0, None
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < args.seconds:
            m = await ws.recv()
            if isinstance(m, bytes):
                frames += 1
                nbytes += len(m)
                last = header(m)
            elif json.loads(m)["type"] == "stats":
                stats = json.loads(m)
        wall = time.perf_counter() - t0
        delays = []
        for i in range(args.trials):
            eps0 = 0.2 + 0.005 * ((i % 2) + 1)
            target = float(np.float32(eps0))
            t_send = time.perf_counter()
            await ws.send(json.dumps({"type": "set_eps0", "eps0": eps0}))
            while True:
                m = await ws.recv()
                if isinstance(m, bytes) and header(m)["eps0"] == target:
                    delays.append(time.perf_counter() - t_send)
                    break
            await asyncio.sleep(0.3)
    return {"fps": frames / wall, "MB_per_s": nbytes / wall / 1e6, "frame": last,
            "steps_per_s": stats.get("steps_per_s"), "delays_ms": [1e3 * d for d in delays]}


def stream_args(ap: argparse.ArgumentParser, *, trials: int) -> argparse.ArgumentParser:
    """The options of a streaming benchmark: duration, eps0 trials, accuracy, viewport."""
    ap.add_argument("--seconds", type=float, default=8.0)
    ap.add_argument("--trials", type=int, default=trials)
    ap.add_argument("--accuracy", default="preview")
    ap.add_argument("--width", type=int, default=1280)
    ap.add_argument("--height", type=int, default=400)
    ap.add_argument("--mode", default="window", choices=("window", "tip"))
    return ap


def main() -> None:
    ap = stream_args(argparse.ArgumentParser(description=__doc__.splitlines()[0]), trials=12)
    args = ap.parse_args()
    with server_process() as url:
        r = asyncio.run(bench(url, args))
    d = r["delays_ms"]
    f = r["frame"]
    print(f"paper size, accuracy={args.accuracy}, viewport {args.width}x{args.height} "
          f"({args.mode}): frames of {f['gx']}x{f['gy']} cells")
    print(f"frames delivered: {r['fps']:.1f} /s (cap 30; target >= 25), "
          f"{r['MB_per_s']:.1f} MB/s, simulation {r['steps_per_s']:.0f} steps/s")
    print(f"set_eps0 -> first frame with it: median {statistics.median(d):.0f} ms, "
          f"max {max(d):.0f} ms over {len(d)} trials (target < 250 ms)")


if __name__ == "__main__":
    main()
