"""A shared session belongs to its presenter, not to one socket (real uvicorn server, real
WebSocket clients): a paused shared run outlives the idle limit, a presenter coming back
with its token gets the same run, code and points, viewers ride through, a wrong token
gets nothing, the token never reaches a viewer, and an abandoned share ends after the
grace period."""

from __future__ import annotations

import asyncio
import json

import httpx
import pytest
import websockets

from asynchelpers import run_async
from crackscope.api.settings import Settings
from crackscope.api.testing import running_server
from test_share_ws import SMALL, VIEW, until

pytestmark = pytest.mark.timeout(120)

IDLE_S = 1.5    # the idle limit, shortened: a test outlives it several times over
GRACE_S = 8.0   # the presenter's grace period, shortened


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    settings = Settings(max_live=2, warmup=True, live_idle_s=IDLE_S, share_grace_s=GRACE_S,
                        db_path=tmp_path_factory.mktemp("p") / "j.db")
    with running_server(settings) as (url, app):
        yield url.replace("http://", "ws://") + "/ws/live", url


async def shared_presenter(ws_url: str):
    """A presenter that started a small run, let it break some bonds, and shared it."""
    presenter = await websockets.connect(ws_url, max_size=1 << 24, close_timeout=1)
    await until(presenter, lambda k, m: k == "hello")
    await presenter.send(json.dumps({"type": "start", "params": SMALL, "viewport": VIEW}))
    await until(presenter, lambda k, m: k == "point", limit=60)
    await presenter.send(json.dumps({"type": "share"}))
    shared = (await until(presenter, lambda k, m: k == "shared"))[-1][1]
    return presenter, shared


def active(http: str) -> int:
    return httpx.get(f"{http}/api/health").json()["live"]["active"]


def test_a_paused_shared_run_outlives_the_idle_limit_and_its_presenters_reload(server):
    ws_url, http = server

    async def scenario():
        presenter, shared = await shared_presenter(ws_url)
        code, token = shared["code"], shared["token"]
        assert token and code not in token and shared["grace_s"] == GRACE_S
        viewer = await websockets.connect(f"{ws_url}?watch={code}", max_size=1 << 24)
        joined = await until(viewer, lambda k, m: k == "frame")
        assert all(token not in json.dumps(m) for k, m in joined if k != "frame")
        await presenter.send(json.dumps({"type": "pause"}))
        await until(presenter, lambda k, m: k == "ack" and m["of"] == "pause")
        paused = (await until(viewer, lambda k, m: k == "stats" and m["state"] == "paused"))[-1][1]

        # three idle limits later the paused shared run is still there, still paused
        await asyncio.sleep(3 * IDLE_S)
        later = (await until(viewer, lambda k, m: k == "stats"))[-1][1]
        assert later["state"] == "paused" and later["t"] == paused["t"]
        assert active(http) == 1

        # the presenter's socket goes: the viewer is told, and keeps its socket
        await presenter.close()
        away = await until(viewer, lambda k, m: k == "presenter")
        assert away[-1][1]["state"] == "away" and away[-1][1]["grace_s"] == GRACE_S
        # a wrong token takes nothing: a fresh page of its own
        stranger = await websockets.connect(f"{ws_url}?presenter=not-{token}")
        hello = (await until(stranger, lambda k, m: k == "hello"))[-1][1]
        assert hello["resumed"] is None
        await stranger.close()
        # the token does: the same run (its time, its points), code and token
        back = await websockets.connect(f"{ws_url}?presenter={token}", max_size=1 << 24)
        got = await until(back, lambda k, m: k == "stats")
        kinds = [k for k, _ in got]
        assert got[0][1]["resumed"] == code
        assert kinds[1:3] == ["shared", "started"] and got[1][1]["token"] == token
        assert "point" in kinds  # its V-G points come back with it
        assert got[-1][1]["t"] == paused["t"] and got[-1][1]["state"] == "paused"
        assert (await until(viewer, lambda k, m: k == "presenter"))[-1][1]["state"] == "back"
        # it drives the run again, and the viewer sees it move on
        await back.send(json.dumps({"type": "resume"}))
        await until(viewer, lambda k, m: k == "stats" and m["t"] > paused["t"])
        assert active(http) == 1  # the same slot, no second simulation

        await back.send(json.dumps({"type": "end_share"}))
        await until(viewer, lambda k, m: k == "ended")
        # an unshared paused run idles out as before
        await back.send(json.dumps({"type": "pause"}))
        idle = await until(back, lambda k, m: k == "error" and "CRACKSCOPE_LIVE_IDLE_S" in m["message"],
                           limit=10 * IDLE_S)
        assert idle
        await back.close()
        await viewer.close()

    run_async(scenario())


def test_a_second_socket_with_the_token_takes_the_run_over(server):
    """A network drop the server has not noticed: the presenter's new socket takes the run,
    the old one is closed, and the viewers keep watching the same run."""
    ws_url, http = server

    async def scenario():
        presenter, shared = await shared_presenter(ws_url)
        viewer = await websockets.connect(f"{ws_url}?watch={shared['code']}", max_size=1 << 24)
        first = (await until(viewer, lambda k, m: k == "started"))[-1][1]
        again = await websockets.connect(f"{ws_url}?presenter={shared['token']}", max_size=1 << 24)
        assert (await until(again, lambda k, m: k == "hello"))[-1][1]["resumed"] == shared["code"]
        with pytest.raises(websockets.ConnectionClosed):
            while True:  # the old socket is let go
                await asyncio.wait_for(presenter.recv(), 10)
        await again.send(json.dumps({"type": "set_eps0", "eps0": 0.25}))
        got = await until(viewer, lambda k, m: k == "frame" and abs(m["eps0"] - 0.25) < 1e-6)
        assert "started" not in [k for k, _ in got]  # the same run, not a new one
        assert first["params"]["L"] == SMALL["L"]
        await again.send(json.dumps({"type": "end_share"}))
        await again.close()
        await viewer.close()

    run_async(scenario())


def test_a_share_whose_presenter_does_not_come_back_ends_after_the_grace_period(server):
    ws_url, http = server

    async def scenario():
        presenter, shared = await shared_presenter(ws_url)
        viewer = await websockets.connect(f"{ws_url}?watch={shared['code']}", max_size=1 << 24)
        await until(viewer, lambda k, m: k == "frame")
        await presenter.close()
        await until(viewer, lambda k, m: k == "presenter")
        # frames go on reaching the viewer while the presenter is away
        await until(viewer, lambda k, m: k == "frame")
        ended = await until(viewer, lambda k, m: k == "ended", limit=GRACE_S + 20)
        assert "did not come back" in ended[-1][1]["message"]
        late = await websockets.connect(f"{ws_url}?presenter={shared['token']}")
        assert (await until(late, lambda k, m: k == "hello"))[-1][1]["resumed"] is None
        await late.close()
        await viewer.close()
        for _ in range(100):  # its slot is given back once its thread has ended
            if active(http) == 0:
                break
            await asyncio.sleep(0.1)
        assert active(http) == 0

    run_async(scenario())
