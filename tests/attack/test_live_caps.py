"""Attack: the live side's per-client caps.  Fresh ``X-Crackscope-Client`` ids for every
socket, a place in line kept with pings, sockets that only share, one address taking every
viewer seat, viewers each in a canvas size of its own and flapping it, guessed watch
codes, connect/share/disconnect churn.  Real server processes, real ``websockets``
clients from several loopback addresses."""

from __future__ import annotations

import asyncio
import json
import secrets
import time

import pytest
import websockets
from attackhelpers import run_async, running
from test_live_attacks import RUN, close_code, health, until_type, ws_url
from websockets.asyncio.client import connect

from crackscope.api.schemas import FRAME_HEADER

pytestmark = [pytest.mark.timeout(240), pytest.mark.slow]


def at(source: str, url: str, **kw):
    """A client connection from the loopback address ``source``."""
    return connect(url, local_addr=(source, 0), **kw)


async def start_paused(ws) -> dict:
    await until_type(ws, "hello")
    await ws.send(json.dumps({"type": "start", "params": RUN, "paused": True}))
    return await until_type(ws, "started")


def test_fresh_client_ids_do_not_buy_slots_or_places(tmp_path):
    """One address, a new id on every socket: it gets its 2 sessions and no place in
    line; a client from another address is first in line."""
    env = {"CRACKSCOPE_MAX_LIVE": "2", "CRACKSCOPE_MAX_LIVE_PER_CLIENT": "2",
           "CRACKSCOPE_LIVE_WAITING": "8"}
    with running(tmp_path, env) as srv:
        async def scenario():
            mine, answers = [], []
            for _ in range(10):
                ws = await at("127.0.0.2", ws_url(srv), additional_headers={
                    "X-Crackscope-Client": secrets.token_urlsafe(12)})
                await until_type(ws, "hello")
                await ws.send(json.dumps({"type": "start", "params": RUN, "paused": True}))
                m = json.loads(await asyncio.wait_for(ws.recv(), 30))
                answers.append(m["type"] if m["type"] != "busy" else
                               ("line" if m.get("position") else "refused"))
                mine.append(ws)
            async with at("127.0.0.3", ws_url(srv)) as honest:
                await until_type(honest, "hello")
                await honest.send(json.dumps({"type": "start", "params": RUN}))
                place = await until_type(honest, "busy")
            for ws in mine:
                await ws.close()
            return answers, place
        answers, place = run_async(scenario())
        print(f"10 sockets, fresh ids, one address: {answers}; another address: "
              f"number {place['position']} of {place['waiting']} in line")
        assert answers.count("started") == 2 and "line" not in answers
        assert place["position"] == 1


def test_a_place_in_line_expires_even_with_pings(tmp_path):
    env = {"CRACKSCOPE_MAX_LIVE": "1", "CRACKSCOPE_LIVE_WAIT_S": "2",
           "CRACKSCOPE_MAX_LIVE_PER_CLIENT": "2"}
    with running(tmp_path, env) as srv:
        async def scenario():
            async with at("127.0.0.2", ws_url(srv)) as runner:
                await start_paused(runner)
                async with at("127.0.0.3", ws_url(srv)) as waiter:
                    await until_type(waiter, "hello")
                    await waiter.send(json.dumps({"type": "start", "params": RUN}))
                    await until_type(waiter, "busy")
                    t0, told = time.monotonic(), None

                    async def pings():
                        while True:
                            await waiter.send('{"type": "ping"}')
                            await asyncio.sleep(0.3)
                    pinging = asyncio.create_task(pings())
                    try:
                        while True:
                            m = json.loads(await asyncio.wait_for(waiter.recv(), 10))
                            if m["type"] == "busy" and not m.get("position"):
                                told = m
                    except websockets.ConnectionClosed as exc:
                        return told, time.monotonic() - t0, exc.rcvd and exc.rcvd.code
                    finally:
                        pinging.cancel()
        told, after, code = run_async(scenario())
        print(f"a place in line kept with a ping every 0.3 s: turned away after "
              f"{after and round(after, 1)} s (limit 2 s), close {code}: {told}")
        assert after is not None and code == 1013
        assert "CRACKSCOPE_LIVE_WAIT_S" in told["message"]


def test_share_only_sockets_take_no_class_s_share(tmp_path):
    """16 sockets from one address send only ``share`` and a ping now and then: 2 get a
    code, and all are closed at the idle limit (they never start a run); the teacher
    from another address shares."""
    env = {"CRACKSCOPE_MAX_SHARES": "16", "CRACKSCOPE_LIVE_IDLE_S": "3"}
    with running(tmp_path, env) as srv:
        async def scenario():
            socks = [await at("127.0.0.2", ws_url(srv)) for _ in range(16)]
            got = []
            for ws in socks:
                await until_type(ws, "hello")
                await ws.send('{"type": "share"}')
                m = json.loads(await ws.recv())
                got.append(m["type"])
            async with at("127.0.0.3", ws_url(srv)) as teacher:
                await until_type(teacher, "hello")
                await teacher.send('{"type": "share"}')
                teacher_got = json.loads(await teacher.recv())["type"]
            t0 = time.monotonic()
            for _ in range(10):
                for ws in socks:
                    try:
                        await ws.send('{"type": "ping"}')
                    except websockets.ConnectionClosed:
                        pass
                await asyncio.sleep(0.5)
            codes = await asyncio.gather(*(close_code(ws, 5) for ws in socks))
            return got, teacher_got, codes, time.monotonic() - t0
        got, teacher_got, codes, took = run_async(scenario())
        h = health(srv)["live"]
        print(f"16 share-only sockets: {got.count('shared')} shared; teacher: {teacher_got}; "
              f"close codes {set(codes)}; shares left {h.get('shares')}")
        assert got.count("shared") == 2 and teacher_got == "shared"
        assert set(codes) == {1000} and h["shares"] == 0


def frame_size(data: bytes) -> tuple[int, int]:
    head = FRAME_HEADER.unpack_from(data)
    return head[8], head[9]


async def collect(ws, into) -> None:
    """Every frame's size, into ``into``, until the connection closes."""
    async for m in ws:
        if isinstance(m, bytes):
            into(frame_size(m))


#: canvases small enough that each size bucket makes frames of its own dimensions
SMALL_CANVASES = [(48, 12), (64, 16), (96, 24), (128, 32), (192, 48), (256, 64), (384, 96),
                  (512, 128)]


def test_viewer_seats_and_size_buckets_are_bounded(tmp_path):
    """One address opens 40 viewers of a share (16 seated); viewers from 6 other
    addresses each ask for a canvas size of their own, and one flaps its size every
    0.1 s, then every 5 ms: the session encodes at most 4 sizes, a flapping viewer's size
    changes at most twice a second, and it is closed once it says too much."""
    env = {"CRACKSCOPE_MAX_VIEWERS": "100", "CRACKSCOPE_FRAME_RATE": "30"}
    with running(tmp_path, env) as srv:
        async def scenario():
            async with at("127.0.0.2", ws_url(srv)) as presenter:
                await until_type(presenter, "hello")
                await presenter.send(json.dumps({"type": "start", "params": {
                    "L": 100, "W": 1600, "a0": 200, "eps0": 0.3}}))
                await until_type(presenter, "started")
                await presenter.send('{"type": "share"}')
                code = (await until_type(presenter, "shared"))["code"]
                url = ws_url(srv) + "?watch=" + code
                crowd = [await at("127.0.0.4", url) for _ in range(40)]
                firsts = [json.loads(await ws.recv())["type"] for ws in crowd]
                flapper = await at("127.0.0.11", url)
                await until_type(flapper, "hello")
                sizes, flaps, presenter_frames = set(), [], []

                async def flap(every: float, times: int):
                    try:
                        for k in range(times):
                            w = 200 + 300 * (k % 2)
                            await flapper.send(json.dumps({"type": "view", "width": w,
                                                           "height": w}))
                            await asyncio.sleep(every)
                    except websockets.ConnectionClosed as exc:
                        return exc.rcvd and exc.rcvd.code
                readers = [asyncio.create_task(collect(flapper, flaps.append)),
                           asyncio.create_task(collect(presenter, presenter_frames.append))]
                t0 = time.monotonic()
                await flap(0.1, 28)  # 10 a second: within what a viewer may say
                took = time.monotonic() - t0
                flapper_closed = await flap(0.005, 600)  # 200 a second: too many
                await asyncio.sleep(0.5)
                readers.pop(0).cancel()
                sized = []
                for i in range(12):
                    ws = await at(f"127.0.0.{5 + i % 6}", url)
                    await until_type(ws, "hello")
                    w, h = SMALL_CANVASES[i % len(SMALL_CANVASES)]
                    await ws.send(json.dumps({"type": "view", "width": w, "height": h}))
                    sized.append(ws)
                    readers.append(asyncio.create_task(collect(ws, sizes.add)))
                await asyncio.sleep(3)
                for r in readers:
                    r.cancel()
                changes = sum(1 for a, b in zip(flaps, flaps[1:]) if a != b)
                for ws in crowd + sized + [flapper]:
                    await ws.close()
                return firsts, sizes - set(presenter_frames), changes, took, len(flaps), \
                    flapper_closed
        firsts, sizes, changes, took, flap_frames, flapper_closed = run_async(scenario())
        print(f"40 viewers from one address: {firsts.count('hello')} seated; 8 sizes asked, "
              f"{len(sizes)} frame sizes sent besides the presenter's own: {sorted(sizes)}; the flapper's frames changed "
              f"size {changes} times in {took:.1f} s ({flap_frames} frames), then closed with {flapper_closed}")
        assert firsts.count("hello") == 16
        assert len(sizes) <= 4
        assert changes <= 2 * (took + 0.5) + 2 and flapper_closed == 1008


def test_a_code_guesser_is_slowed_and_stopped(tmp_path):
    with running(tmp_path, {"CRACKSCOPE_WATCH_MISSES_PER_MINUTE": "30"}) as srv:
        async def scenario():
            async with at("127.0.0.2", ws_url(srv)) as presenter:
                await until_type(presenter, "hello")
                await presenter.send('{"type": "share"}')
                code = (await until_type(presenter, "shared"))["code"]
                t0 = time.monotonic()
                for i in range(40):
                    async with at("127.0.0.3", ws_url(srv) + f"?watch=ZZZZ{i:02d}") as ws:
                        await ws.recv()
                rate = 40 / (time.monotonic() - t0)
                async with at("127.0.0.3", ws_url(srv) + "?watch=" + code) as ws:
                    guesser = json.loads(await ws.recv())["type"]
                async with at("127.0.0.4", ws_url(srv) + "?watch=" + code) as ws:
                    other = json.loads(await ws.recv())["type"]
                return rate, guesser, other
        rate, guesser, other = run_async(scenario())
        print(f"a guesser tried {rate:.1f} codes/s; after 40 misses the right code gives it "
              f"{guesser!r}; another address gets {other!r}")
        assert guesser == "ended" and other == "hello"


def test_share_churn_logs_no_traceback(tmp_path):
    with running(tmp_path) as srv:
        async def cycle(i):
            try:
                async with at(f"127.0.0.{2 + i % 4}", ws_url(srv)) as p:
                    await until_type(p, "hello")
                    await p.send('{"type": "share"}')
                    code = (await until_type(p, "shared"))["code"]
                    v = await at(f"127.0.0.{6 + i % 4}", ws_url(srv) + "?watch=" + code)
                    await until_type(v, "hello")
                    v.transport.abort()  # the viewer vanishes (a reset) as the share ends
            except (websockets.ConnectionClosed, OSError):
                pass

        async def scenario():
            for k in range(0, 400, 8):
                await asyncio.gather(*(cycle(k + j) for j in range(8)))
        run_async(scenario())
        time.sleep(1)
        log = srv.text()
        print(f"400 connect/share/watch/leave-together cycles: {log.count('Traceback')} tracebacks")
        assert "Traceback" not in log
