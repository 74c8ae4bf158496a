"""Shared sessions over real WebSocket clients against a real uvicorn server: viewers get
the presenter's frames and events, cannot drive, hold no live slot, and are told when the
presenter leaves."""

from __future__ import annotations

import asyncio
import json
import time

import httpx
import pytest
import websockets

from asynchelpers import run_async
from crackscope.api.settings import Settings
from crackscope.api.testing import running_server
from crackscope.observers.frames import decode_frame

pytestmark = pytest.mark.timeout(120)

SMALL = {"L": 20, "W": 160, "a0": 40, "eps0": 0.2}
VIEW = {"width": 200, "height": 40, "mode": "window"}


async def until(ws, pred, limit=20.0):
    """Messages (decoded) until ``pred(kind, msg)``; returns them in order."""
    got = []
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        raw = await asyncio.wait_for(ws.recv(), limit)
        kind, msg = (("frame", decode_frame(raw)) if isinstance(raw, bytes)
                     else (json.loads(raw)["type"], json.loads(raw)))
        got.append((kind, msg))
        if pred(kind, msg):
            return got
    raise AssertionError(f"timed out after {[k for k, _ in got][-20:]}")


async def same_instant(a, b, limit=20.0) -> tuple[bytes, bytes]:
    """Two viewers' frames, read side by side (a viewer that is not read falls behind),
    until both have one of the same instant: its bytes as each got them."""
    got: tuple[dict, dict] = ({}, {})

    async def read(i, ws):
        while not got[0].keys() & got[1].keys():
            raw = await ws.recv()
            if isinstance(raw, bytes):
                got[i][decode_frame(raw)["seq"]] = raw

    readers = [asyncio.create_task(read(i, ws)) for i, ws in enumerate((a, b))]
    done, waiting = await asyncio.wait(readers, timeout=limit,
                                       return_when=asyncio.FIRST_COMPLETED)
    for r in waiting:
        r.cancel()
    for r in done:
        r.result()  # a reader's error (a closed socket) fails the test
    common = got[0].keys() & got[1].keys()
    assert common, f"no common instant in {limit} s: {sorted(got[0])} vs {sorted(got[1])}"
    seq = max(common)
    return got[0][seq], got[1][seq]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    settings = Settings(max_live=1, warmup=True, share_grace_s=2.0,  # a left share frees its slot soon
                        db_path=tmp_path_factory.mktemp("s") / "j.db")
    with running_server(settings) as (url, app):
        yield url.replace("http://", "ws://") + "/ws/live", url


def test_viewers_follow_cannot_drive_and_are_told_when_the_presenter_ends_the_share(server):
    ws_url, http = server

    async def scenario():
        presenter = await websockets.connect(ws_url, max_size=1 << 24)
        await until(presenter, lambda k, m: k == "hello")
        await presenter.send(json.dumps({"type": "start", "params": SMALL, "viewport": VIEW}))
        await until(presenter, lambda k, m: k == "frame" and m["tip"] > 45)
        await presenter.send(json.dumps({"type": "share"}))
        shared = await until(presenter, lambda k, m: k == "shared")
        code = shared[-1][1]["code"]
        assert len(code) == 6

        viewers = [await websockets.connect(f"{ws_url}?watch={code.lower()}", max_size=1 << 24)
                   for _ in range(3)]
        for v in viewers:
            got = await until(v, lambda k, m: k == "frame")
            kinds = [k for k, _ in got]
            assert kinds[0] == "hello" and got[0][1]["watching"] == code
            assert "started" in kinds  # a late joiner learns the run's parameters
            assert dict(got[kinds.index("started")][1]["params"])["L"] == 20
        # one simulation however many watch: the cap (1) is not taken by viewers
        assert httpx.get(f"{http}/api/health").json()["live"]["active"] == 1

        # the presenter's eps0 reaches every viewer
        await presenter.send(json.dumps({"type": "set_eps0", "eps0": 0.25}))
        for v in viewers:
            await until(v, lambda k, m: k == "frame" and abs(m["eps0"] - 0.25) < 1e-6)
        # a viewer cannot drive: refused, and the run keeps the presenter's eps0
        await viewers[0].send(json.dumps({"type": "set_eps0", "eps0": 0.1}))
        err = await until(viewers[0], lambda k, m: k == "error")
        assert "only its presenter drives it" in err[-1][1]["message"]
        await viewers[0].send(json.dumps({"type": "pause"}))
        await until(viewers[0], lambda k, m: k == "error")
        stats = await until(viewers[1], lambda k, m: k == "stats" and m["t"] > 0)
        assert stats[-1][1]["eps0"] == pytest.approx(0.25) and stats[-1][1]["state"] == "running"

        # the presenter ends the share: every viewer is told, and its socket closes
        await presenter.send(json.dumps({"type": "end_share"}))
        await until(presenter, lambda k, m: k == "unshared" and m["code"] == code)
        for v in viewers:
            got = await until(v, lambda k, m: k == "ended", limit=10)
            assert "presenter ended" in got[-1][1]["message"]
            with pytest.raises(websockets.ConnectionClosed):
                await asyncio.wait_for(v.recv(), 10)
        # and the code is gone
        late = await websockets.connect(f"{ws_url}?watch={code}")
        got = await until(late, lambda k, m: k == "ended")
        assert "no shared session" in got[-1][1]["message"]
        await late.close()
        await presenter.close()

    run_async(scenario())


def test_viewers_get_frames_of_their_canvas_size_encoded_once_per_bucket(server):
    """Each size bucket gets its own frame of the same instant; viewers of one bucket get the
    same bytes; a viewer that says no size gets the presenter's."""
    ws_url, _ = server
    view = {"width": 1600, "height": 400, "mode": "window"}

    async def frames_of(ws, n):
        got = await until(ws, lambda k, m, c=[0]: k == "frame" and (c.__setitem__(0, c[0] + 1)
                                                                      or c[0] >= n))
        return [m for k, m in got if k == "frame"][-1]

    async def scenario():
        presenter = await websockets.connect(ws_url, max_size=1 << 24)
        await until(presenter, lambda k, m: k == "hello")
        await presenter.send(json.dumps({"type": "start", "params": SMALL, "viewport": view}))
        await until(presenter, lambda k, m: k == "frame")
        await presenter.send(json.dumps({"type": "share"}))
        code = (await until(presenter, lambda k, m: k == "shared"))[-1][1]["code"]
        phone = [await websockets.connect(f"{ws_url}?watch={code}", max_size=1 << 24)
                 for _ in range(2)]
        plain = await websockets.connect(f"{ws_url}?watch={code}", max_size=1 << 24)
        for v in phone:
            await until(v, lambda k, m: k == "hello")
            await v.send(json.dumps({"type": "view", "width": 40, "height": 14,
                                     "mode": "lab", "span": 50}))
        # a bad size is refused with the field named, and the viewer keeps watching
        await plain.send(json.dumps({"type": "view", "width": 2, "height": 12}))
        err = await until(plain, lambda k, m: k == "error")
        assert "width" in err[-1][1]["message"]
        a, b, c = [await frames_of(v, 8) for v in (*phone, plain)]
        own = await frames_of(presenter, 3)
        assert own["gx"] == c["gx"] == 51 and own["sx"] == 1  # the presenter's size: every column
        # the phone's bucket, 48 x 16 (the smallest covering its 40 x 14): within the bucket's
        # pixels and its budget of 48 * 16 / 8 cells
        assert a["sx"] >= 2 and a["gx"] <= 48 and a["gx"] * a["gy"] <= 2 * 48 * 16 / 8
        x, y = await same_instant(*phone)  # same bucket, same bytes of the same instant
        assert x == y and decode_frame(x)["gx"] == a["gx"]
        for ws in (*phone, plain, presenter):
            await ws.close()

    run_async(scenario())


def test_a_presenter_that_acknowledges_has_at_most_two_frames_on_their_way(server):
    """A page acknowledges each frame it drew (``seen``): one that stops drawing gets no
    more than two frames, and fresh ones again once it acknowledges."""
    ws_url, _ = server

    async def scenario():
        ws = await websockets.connect(ws_url, max_size=1 << 24)
        await until(ws, lambda k, m: k == "hello")
        await ws.send(json.dumps({"type": "start", "params": SMALL, "viewport": VIEW}))
        await until(ws, lambda k, m: k == "frame")
        await ws.send(json.dumps({"type": "seen"}))  # from now on it acknowledges
        frames, t_sim, t0 = [], 0.0, time.monotonic()
        while time.monotonic() - t0 < 1.5:  # draws nothing for 1.5 s
            try:
                raw = await asyncio.wait_for(ws.recv(), 0.2)
            except asyncio.TimeoutError:
                continue
            if isinstance(raw, bytes):
                frames.append(decode_frame(raw)["seq"])
            elif json.loads(raw)["type"] == "stats":
                t_sim = json.loads(raw)["t"]
        assert 1 <= len(frames) <= 2, frames
        await ws.send(json.dumps({"type": "seen"}))
        await ws.send(json.dumps({"type": "seen"}))
        got = await until(ws, lambda k, m: k == "frame")
        # the next frame is a fresh one, made once the page could take it: none was made
        # in vain meanwhile (the run went on)
        frame = [m for k, m in got if k == "frame"][-1]
        assert frame["seq"] <= frames[-1] + 2 and frame["t"] >= t_sim > 0
        await ws.close()

    run_async(scenario())
