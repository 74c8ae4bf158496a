"""Shared-session benchmark (not a test): one presenter and N real viewer WebSocket clients
against a real server process, at the paper's size.

Prints the frames per second each viewer receives and the delay from the presenter's
``set_eps0`` to the first frame carrying the new eps0 at every viewer
(targets: 30 viewers each >= 20 frames/s, every viewer within 250 ms).

    .venv/bin/python benchmarks/bench_share.py [--viewers 30] [--seconds 8] [--trials 6]
        [--width 1280 --height 400] [--mode window]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import websockets.asyncio.client as wsc

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_live import header, server_process, start_run, stream_args  # noqa: E402


class ViewerClient:
    def __init__(self):
        self.frames = 0
        self.nbytes = 0
        self.seen: dict[float, float] = {}  # eps0 -> first arrival time
        self.counting = False

    async def run(self, uri: str, ready: asyncio.Event, stop: asyncio.Event):
        # a page handles each message as it comes: no read-ahead queue of 16 frames
        async with wsc.connect(uri, max_size=None, max_queue=1, compression=None) as ws:
            hello = json.loads(await ws.recv())
            assert hello.get("watching"), hello
            ready.set()
            while not stop.is_set():
                try:
                    m = await asyncio.wait_for(ws.recv(), 1.0)
                except asyncio.TimeoutError:
                    continue
                if isinstance(m, bytes):
                    await ws.send('{"type":"seen"}')  # as the page does
                    eps0 = header(m)["eps0"]
                    self.seen.setdefault(eps0, time.perf_counter())
                    if self.counting:
                        self.frames += 1
                        self.nbytes += len(m)


async def bench(url: str, args) -> dict:
    uri = url.replace("http", "ws") + "/ws/live"
    async with wsc.connect(uri, max_size=None) as ws:
        await start_run(ws, args)
        await ws.send(json.dumps({"type": "share"}))
        while True:
            m = await ws.recv()
            if isinstance(m, str) and json.loads(m)["type"] == "shared":
                code = json.loads(m)["code"]
                break

        async def drain():  # the presenter reads as a page would
            n = 0
            while True:
                m = await ws.recv()
                n += isinstance(m, bytes)
                drain.frames = n
        drain.frames = 0
        presenter = asyncio.create_task(drain())
        stop = asyncio.Event()
        viewers = [ViewerClient() for _ in range(args.viewers)]
        readies = [asyncio.Event() for _ in viewers]
        tasks = [asyncio.create_task(v.run(f"{uri}?watch={code}", r, stop))
                 for v, r in zip(viewers, readies)]
        await asyncio.wait_for(asyncio.gather(*(r.wait() for r in readies)), 60)
        await asyncio.sleep(1.5)
        for v in viewers:
            v.counting = True
        p0, t0 = drain.frames, time.perf_counter()
        await asyncio.sleep(args.seconds)
        wall = time.perf_counter() - t0
        for v in viewers:
            v.counting = False
        presenter_fps = (drain.frames - p0) / wall
        delays = []
        for i in range(args.trials):
            eps0 = 0.2 + 0.005 * (i + 1)
            target = float(np.float32(eps0))
            t_send = time.perf_counter()
            await ws.send(json.dumps({"type": "set_eps0", "eps0": eps0}))
            deadline = t_send + 5.0
            while time.perf_counter() < deadline and not all(target in v.seen for v in viewers):
                await asyncio.sleep(0.005)
            delays.append([1e3 * (v.seen.get(target, deadline) - t_send) for v in viewers])
            await asyncio.sleep(0.3)
        stop.set()
        await asyncio.gather(*tasks, return_exceptions=True)
        presenter.cancel()
    fps = [v.frames / wall for v in viewers]
    return {"fps": fps, "MB_per_s": sum(v.nbytes for v in viewers) / wall / 1e6,
            "presenter_fps": presenter_fps, "delays": delays}


def main() -> None:
    ap = stream_args(argparse.ArgumentParser(description=__doc__.splitlines()[0]), trials=6)
    ap.add_argument("--viewers", type=int, default=30)
    args = ap.parse_args()
    with server_process() as url:
        r = asyncio.run(bench(url, args))
    fps = sorted(r["fps"])
    worst = [max(d) for d in r["delays"]]
    every = [x for d in r["delays"] for x in d]
    print(f"paper size, accuracy={args.accuracy}, viewport {args.width}x{args.height} ({args.mode}), "
          f"{args.viewers} viewers + the presenter")
    print(f"| viewers | frames/s per viewer: min / median / max | presenter frames/s | "
          f"to all viewers MB/s | eps0 -> every viewer: median / worst (ms) |")
    print(f"| {args.viewers} | {fps[0]:.1f} / {statistics.median(fps):.1f} / {fps[-1]:.1f} | "
          f"{r['presenter_fps']:.1f} | {r['MB_per_s']:.0f} | "
          f"{statistics.median(every):.0f} / {max(worst):.0f} |")
    print("targets: each viewer >= 20 frames/s; every viewer within 250 ms")


if __name__ == "__main__":
    main()
