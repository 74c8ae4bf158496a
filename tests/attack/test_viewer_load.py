"""Attack: 100 viewers of one shared session, each asking for a canvas size of its own and
then flapping it every 5 ms.  The session encodes at most ``CRACKSCOPE_MAX_VIEW_SIZES``
sizes (a viewer gets the nearest), so the presenter keeps its frames.  Prints the
presenter's frames per second alone and under the viewers (a figure, not asserted: tests
assert behaviour); asserts the number of frame sizes sent."""

from __future__ import annotations

import asyncio
import json
import multiprocessing
import time

import pytest
from attackhelpers import run_async, running
from test_live_attacks import until_type, ws_url
from test_live_caps import at, frame_size

from crackscope.api.schemas import FRAME_HEADER

pytestmark = [pytest.mark.timeout(420), pytest.mark.slow]

VIEWERS = 100
PRESENTER_RUN = {"L": 100, "W": 1600, "a0": 200, "eps0": 0.3}


async def frames_per_s(ws, seconds: float) -> float:
    n, t0 = 0, time.monotonic()
    while time.monotonic() - t0 < seconds:
        try:
            m = await asyncio.wait_for(ws.recv(), 0.5)
        except TimeoutError:
            continue
        n += isinstance(m, bytes)
    return n / seconds


def flap_elsewhere(url: str, viewers: int, seconds: float) -> None:
    """In a process of its own (so that the measuring client keeps its CPU): ``viewers``
    more viewers, each changing its canvas size every 5 ms."""
    async def one(i):
        async with at(f"127.0.0.{20 + i % 8}", url, max_size=None) as ws:
            t0, k = time.monotonic(), 0
            while time.monotonic() - t0 < seconds:
                w = 64 + 8 * ((i + k) % VIEWERS)
                await ws.send(json.dumps({"type": "view", "width": w, "height": w // 4}))
                await asyncio.sleep(0.005)
                k += 1

    async def all_of_them():
        await asyncio.gather(*(one(i) for i in range(viewers)), return_exceptions=True)
    asyncio.run(all_of_them())


def test_viewers_in_sizes_of_their_own_leave_the_presenter_its_frames(tmp_path):
    env = {"CRACKSCOPE_MAX_VIEWERS": str(2 * VIEWERS)}
    with running(tmp_path, env) as srv:
        async def scenario():
            async with at("127.0.0.2", ws_url(srv), max_size=None) as presenter:
                await until_type(presenter, "hello")
                await presenter.send(json.dumps({"type": "start", "params": PRESENTER_RUN}))
                await until_type(presenter, "started")
                await presenter.send('{"type": "share"}')
                code = (await until_type(presenter, "shared"))["code"]
                while not isinstance(await asyncio.wait_for(presenter.recv(), 280), bytes):
                    pass  # the kernels load (compiled on a first run)
                await frames_per_s(presenter, 2)  # the run settles
                alone = await frames_per_s(presenter, 4)
                url = ws_url(srv) + "?watch=" + code
                viewers, by_instant = [], {}
                for i in range(VIEWERS):
                    ws = await at(f"127.0.0.{3 + i % 10}", url, max_size=None)
                    await until_type(ws, "hello")
                    await ws.send(json.dumps({"type": "view", "width": 64 + 8 * i,
                                              "height": 16 + 2 * i}))
                    viewers.append(ws)

                async def read(ws):
                    async for m in ws:
                        if isinstance(m, bytes):
                            seq = FRAME_HEADER.unpack_from(m)[1]
                            by_instant.setdefault(seq, set()).add(frame_size(m))
                readers = [asyncio.create_task(read(ws)) for ws in viewers]
                loaded = await frames_per_s(presenter, 4)
                flapper = multiprocessing.get_context("fork").Process(
                    target=flap_elsewhere, args=(url, VIEWERS // 2, 6.0))
                flapper.start()
                await asyncio.sleep(1.0)
                flapping = await frames_per_s(presenter, 4)
                flapper.join(10)
                for t in readers:
                    t.cancel()
                for ws in viewers:
                    await ws.close()
                return alone, loaded, flapping, max(map(len, by_instant.values()), default=0)
        alone, loaded, flapping, most = run_async(scenario())
        print(f"presenter frames/s: {alone:.1f} alone, {loaded:.1f} with {VIEWERS} viewers "
              f"in sizes of their own, {flapping:.1f} with {VIEWERS // 2} more flapping theirs "
              f"every 5 ms; at most {most} sizes of one instant sent to viewers")
        assert 1 <= most <= 4 + 1  # the buckets, and the presenter's own frame for a viewer
        # whose bucket is not encoded yet
