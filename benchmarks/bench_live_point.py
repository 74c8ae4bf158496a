"""Time from an eps0 change to the live V-G point of the new eps0, over a real WebSocket to a
real server, at G/G0 from 1.3 x the lower bound to 0.99, with optional CPU hogs beside it.

    .venv/bin/python benchmarks/bench_live_point.py [--accuracy quick] [--L 200] [--hogs 2]
        [--limit 60]

One run at the paper's size starts at the middle G; each row moves it to the next G (in a
walk up and then down) and waits for the first ``point`` of that eps0, at most ``--limit`` s.
``--hogs N`` starts N busy-looping processes (the load a lecture laptop has with a browser
and slides); the load average is printed beside each row.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import multiprocessing
import os
import time

import websockets

from crackscope.api.settings import Settings
from crackscope.api.testing import running_server
from crackscope.steady import limits

RATIOS_OF_LOWER = (1.3, 2.0)
G_FRACTIONS = (0.1, 0.33, 0.6, 0.9, 0.99)


def hog() -> None:
    while True:
        pass


async def next_point(ws, eps0: float, limit: float) -> float | None:
    t0 = time.monotonic()
    while (left := limit - (time.monotonic() - t0)) > 0:
        try:
            raw = await asyncio.wait_for(ws.recv(), left)
        except asyncio.TimeoutError:
            return None
        if isinstance(raw, str):
            m = json.loads(raw)
            if m["type"] == "point" and abs(m["eps0"] - eps0) < 1e-9 and not m.get("arrested"):
                return time.monotonic() - t0
            if m["type"] == "stopped":
                return None
    return None


async def walk(url: str, a) -> None:
    n = int(a.L)
    lb = limits(n)["V_to_0"]["G_over_G0"]
    gs = sorted({*(r * lb for r in RATIOS_OF_LOWER), *G_FRACTIONS})
    eps_c = 0.35
    eps = [eps_c * g**0.5 for g in gs]
    order = eps[len(eps) // 2:] + list(reversed(eps[: len(eps) // 2]))
    async with websockets.connect(url, max_size=1 << 24) as ws:
        await ws.recv()  # hello
        start = {"type": "start", "params": {"L": a.L, "W": 8 * a.L, "a0": 2 * a.L, "eps0": order[0]},
                 "accuracy": a.accuracy, "viewport": {"width": 400, "height": 100, "mode": "tip"}}
        t0 = time.monotonic()
        await ws.send(json.dumps(start))
        first = await next_point(ws, order[0], a.limit)
        print(f"| start at G/G0 = {(order[0] / eps_c) ** 2:.4g} | {fmt(first)} | {load()} |", flush=True)
        for e in order[1:]:
            await ws.send(json.dumps({"type": "set_eps0", "eps0": e}))
            got = await next_point(ws, e, a.limit)
            print(f"| to G/G0 = {(e / eps_c) ** 2:.4g} ({(e / eps_c) ** 2 / lb:.3g} x lower) | {fmt(got)} | {load()} |",
                  flush=True)
        print(f"(whole walk {time.monotonic() - t0:.0f} s)")


def fmt(t: float | None) -> str:
    return "none" if t is None else f"{t:.1f} s"


def load() -> str:
    return f"{os.getloadavg()[0]:.1f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--accuracy", default="quick")
    ap.add_argument("--L", type=float, default=200.0)
    ap.add_argument("--hogs", type=int, default=0)
    ap.add_argument("--limit", type=float, default=60.0)
    a = ap.parse_args()
    hogs = [multiprocessing.Process(target=hog, daemon=True) for _ in range(a.hogs)]
    for h in hogs:
        h.start()
    try:
        with running_server(Settings(max_live=1)) as (url, _):
            print(f"accuracy {a.accuracy}, L/d = {a.L:g}, {a.hogs} CPU hogs, {os.cpu_count()} cores")
            print("| eps0 change | time to its live point | load |\n|---|---|---|")
            asyncio.run(walk(url.replace("http://", "ws://") + "/ws/live", a))
    finally:
        for h in hogs:
            h.terminate()


if __name__ == "__main__":
    main()
