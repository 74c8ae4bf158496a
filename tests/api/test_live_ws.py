"""Protocol tests of /ws/live with real WebSocket clients against the app."""

from __future__ import annotations

import asyncio
import json
import time

import pytest
from starlette.testclient import TestClient

from asynchelpers import run_async
from crackscope.api import create_app
from crackscope.api.schemas import FRAME_MAGIC, SERVER_MESSAGE
from crackscope.api.settings import Settings
from crackscope.observers.frames import decode_frame

pytestmark = pytest.mark.timeout(90)

SMALL = {"L": 40, "W": 200, "a0": 50, "eps0": 0.2}
VIEW = {"width": 200, "height": 30, "mode": "window"}


@pytest.fixture(scope="module")
def module_client():
    app = create_app(Settings(max_live=3, warmup=True))
    with TestClient(app) as c:
        yield c


@pytest.fixture
def client(module_client):
    """The module's app, with every slot given back before the next test starts: a slot
    follows its session's thread, which ends after the socket has closed, and all of
    this module's sockets are one client (two slots at most)."""
    yield module_client
    deadline = time.monotonic() + 10.0
    while module_client.get("/api/health").json()["live"]["active"]:
        assert time.monotonic() < deadline, "a closed session kept its live slot"
        time.sleep(0.02)


def recv(ws, until, limit=20.0):
    """Receive until ``until(kind, payload)`` is true; returns what came, by kind."""
    got: dict[str, list] = {}
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        m = ws.receive()
        if m["type"] == "websocket.close":
            got.setdefault("close", []).append(m)
            return got
        if m.get("bytes") is not None:
            kind, payload = "frame", decode_frame(m["bytes"])
        else:
            payload = json.loads(m["text"])
            SERVER_MESSAGE.validate_python(payload)  # every message follows the schema
            kind = payload["type"]
        got.setdefault(kind, []).append(payload)
        if until(kind, payload):
            return got
    raise AssertionError(f"timed out; got {[(k, len(v)) for k, v in got.items()]}")


def test_health_docs_and_assets(client):
    h = client.get("/api/health").json()
    assert h["status"] == "ok" and h["live"]["max"] == 3
    page = client.get("/")
    assert page.status_code == 200 and 'id="jobs-panel"' in page.text
    assert "/vendor/plotly.min.js" in page.text and "cdn" not in page.text.lower()
    js = client.get("/vendor/plotly.min.js")
    assert js.status_code == 200 and len(js.content) > 1_000_000
    assert client.get("/src/main.js").status_code == 200
    assert client.get("/docs").status_code == 200


def test_start_streams_binary_frames_and_events(client):
    with client.websocket_connect("/ws/live") as ws:
        hello = ws.receive_json()
        assert hello["type"] == "hello" and "fast-sharp" in hello["scenes"]
        ws.send_json({"type": "start", "params": SMALL, "viewport": VIEW})
        frames = 0

        def enough(kind, p):
            nonlocal frames
            frames += kind == "frame"
            return frames >= 5

        got = recv(ws, enough)
        started = got["started"][0]
        assert started["params"]["L"] == 40 and started["accuracy"] == "preview"
        f = got["frame"][-1]
        assert f["magic"] == FRAME_MAGIC
        assert f["gx"] <= VIEW["width"] and f["gy"] <= VIEW["height"] and f["sy"] > 1
        assert {f["m"], f["m"] + 1} <= set(f["rows"].tolist())
        assert f["tip"] >= 50 and f["x0"] == f["win0"]
        # the crack layer is broken behind the tip and intact ahead of it
        r = f["rows"].tolist().index(f["m"])
        tip_col = (f["tip"] - f["x0"]) // f["sx"]
        assert f["stretch"][max(0, tip_col - 3), r] == 255
        assert f["stretch"][min(f["gx"] - 1, tip_col + 2), r] < 255
        got = recv(ws, lambda k, p: k == "breaks")
        assert all(len(row) == 5 for row in got["breaks"][-1]["items"])
        stats = recv(ws, lambda k, p: k == "stats")["stats"][-1]
        assert stats["x_tip"] > 50 and stats["state"] == "running"
        assert stats["G_over_G0"] == pytest.approx((0.2 / 0.35) ** 2)


def test_set_eps0_changes_G_and_then_V(client):
    with client.websocket_connect("/ws/live") as ws:
        ws.receive_json()
        ws.send_json({"type": "start", "params": SMALL, "viewport": VIEW})
        p1 = recv(ws, lambda k, p: k == "point")["point"][-1]
        assert p1["V"] > 0 and p1["G_over_G0"] == pytest.approx((0.2 / 0.35) ** 2)
        t_set = time.monotonic()
        ws.send_json({"type": "set_eps0", "eps0": 0.3})
        # the next stats and frames report the new G/G0 at once
        st = recv(ws, lambda k, p: k == "stats" and p["eps0"] == 0.3, limit=2.0)["stats"][-1]
        assert st["G_over_G0"] == pytest.approx((0.3 / 0.35) ** 2)
        fr = recv(ws, lambda k, p: k == "frame" and abs(p["eps0"] - 0.3) < 1e-6, limit=1.0)
        assert fr["frame"][-1]["eps0"] == pytest.approx(0.3)
        # and, within a bounded time, the V estimate of the new segment follows
        got = recv(ws, lambda k, p: k == "stats" and p["segment"] > p1["segment"]
                   and p["V"] is not None and p["V"] > 1.3 * p1["V"], limit=40.0)
        assert got["stats"][-1]["eps0"] == 0.3
        assert time.monotonic() - t_set < 40.0


def test_bad_messages_get_errors_and_connection_stays_usable(client):
    with client.websocket_connect("/ws/live") as ws:
        ws.receive_json()
        cases = [
            ("not json", "invalid"),
            (json.dumps({"type": "fly"}), "unknown message type 'fly'"),
            (json.dumps({"type": "set_eps0"}), "eps0"),
            (json.dumps({"type": "set_eps0", "eps0": 0.1}), "send 'start' first"),
            (json.dumps({"type": "start", "params": {"L": 40, "W": 200, "a0": 50, "eps0": 0.4}}),
             "below eps_c"),
            (json.dumps({"type": "start", "params": {"L": 40.5}}), "L/d"),
            (json.dumps({"type": "start", "scene": "nope"}), "no scene preset"),
            (json.dumps({"type": "start", "params": SMALL, "preset": "nope"}),
             "preset: no scene preset 'nope'"),
            (json.dumps({"type": "start", "params": SMALL, "preset": "mid-regime"}),
             "preset: these parameters are not preset 'mid-regime'"),
            (json.dumps({"type": "start", "params": SMALL, "preset": "inertia-demo"}),
             "preset: preset 'inertia-demo' switches on effects"),
            (json.dumps({"type": "speed", "factor": 3}), "factor"),
        ]
        for text, needle in cases:
            ws.send_text(text)
            err = recv(ws, lambda k, p: k in ("error", "ack"))
            assert "error" in err, text
            assert needle in err["error"][-1]["message"], (text, err["error"][-1])
        ws.send_bytes(b"\x00\x01")
        assert "binary" in recv(ws, lambda k, p: k == "error")["error"][-1]["message"]
        ws.send_json({"type": "ping"})
        assert recv(ws, lambda k, p: k == "ack")["ack"][-1]["of"] == "ping"


def test_scene_start_and_controls(client):
    with client.websocket_connect("/ws/live") as ws:
        ws.receive_json()
        ws.send_json({"type": "start", "scene": "fast-sharp", "paused": True,
                      "viewport": {"width": 100, "height": 50, "mode": "tip", "span": 60}})
        got = recv(ws, lambda k, p: k == "frame")
        assert got["started"][0]["params"]["eps0"] == 0.345
        assert got["started"][0]["scene"] == "fast-sharp"
        f = got["frame"][-1]
        assert f["flags"] & 1 and f["gx"] <= 60
        ws.send_json({"type": "step", "breaks": 3})
        tip0 = f["tip"]
        got = recv(ws, lambda k, p: k == "frame" and p["tip"] >= tip0 + 3, limit=10.0)
        ws.send_json({"type": "reset"})
        got = recv(ws, lambda k, p: k == "started")
        ws.send_json({"type": "pause"})
        assert recv(ws, lambda k, p: k == "ack" and p["of"] == "pause")["ack"][-1]["state"] == "paused"


def test_a_start_by_params_names_its_preset_in_started(client):
    """A page starts presets by their parameters: the preset it names is echoed as the run's
    scene (and a start that names none has none, even with a preset's parameters)."""
    from crackscope.scene import preset_catalog

    arrest = preset_catalog()["arrest"]["params"]
    with client.websocket_connect("/ws/live") as ws:
        ws.receive_json()
        ws.send_json({"type": "start", "params": arrest, "preset": "arrest", "paused": True,
                      "viewport": VIEW})
        assert recv(ws, lambda k, p: k == "started")["started"][-1]["scene"] == "arrest"
        ws.send_json({"type": "reset"})
        assert recv(ws, lambda k, p: k == "started")["started"][-1]["scene"] == "arrest"
        ws.send_json({"type": "set_eps0", "eps0": 0.1})  # no longer the preset: a reset says so
        ws.send_json({"type": "reset"})
        assert recv(ws, lambda k, p: k == "started")["started"][-1]["scene"] is None
        ws.send_json({"type": "start", "params": arrest, "paused": True, "viewport": VIEW})
        assert recv(ws, lambda k, p: k == "started")["started"][-1]["scene"] is None


def until(ws, pred):
    while not pred(msg := ws.receive_json()):
        pass
    return msg


def start(ws, **extra) -> None:
    ws.send_json({"type": "start", "params": SMALL, "paused": True, **extra})


def test_a_slot_is_taken_by_start_and_disconnect_frees_it():
    app = create_app(Settings(max_live=1, warmup=False))
    with TestClient(app) as c:
        with c.websocket_connect("/ws/live") as first:
            assert first.receive_json()["type"] == "hello"
            with c.websocket_connect("/ws/live") as idle:  # connected, no start: no slot
                assert idle.receive_json()["type"] == "hello"
                idle.send_json({"type": "ping"})
                assert idle.receive_json() == {"type": "ack", "of": "ping", "state": "idle"}
                idle.send_json({"type": "pause"})
                assert "send 'start' first" in idle.receive_json()["message"]
                assert c.get("/api/health").json()["live"]["active"] == 0
                start(first)
                assert until(first, lambda m: m["type"] == "started")
                assert c.get("/api/health").json()["live"]["active"] == 1
                with c.websocket_connect("/ws/live") as second:  # in line, told its place
                    assert second.receive_json()["type"] == "hello"
                    start(second)
                    busy = second.receive_json()
                    assert busy["type"] == "busy" and busy["max_live"] == 1
                    assert (busy["position"], busy["waiting"]) == (1, 1)
                    second.send_json({"type": "ping"})  # answered in line
                    assert second.receive_json()["state"] == "waiting"
                    h = c.get("/api/health").json()["live"]
                    assert (h["active"], h["threads"], h["waiting"]) == (1, 1, 1)
        t0 = time.monotonic()
        while c.get("/api/health").json()["live"]["active"] and time.monotonic() - t0 < 2:
            time.sleep(0.01)
        h = c.get("/api/health").json()["live"]
        assert (h["active"], h["threads"], h["waiting"]) == (0, 0, 0)
        with c.websocket_connect("/ws/live") as third:
            assert third.receive_json()["type"] == "hello"
            start(third)
            assert until(third, lambda m: m["type"] in ("started", "busy"))["type"] == "started"


def test_the_first_in_line_takes_the_slot_that_frees():
    app = create_app(Settings(max_live=1, max_live_per_client=3, warmup=False))
    with TestClient(app) as c:
        first = c.websocket_connect("/ws/live")
        assert first.__enter__().receive_json()["type"] == "hello"
        start(first)
        until(first, lambda m: m["type"] == "started")
        with c.websocket_connect("/ws/live") as second, c.websocket_connect("/ws/live") as third:
            for ws in (second, third):
                assert ws.receive_json()["type"] == "hello"
                start(ws)
                ws.send_json({"type": "speed", "factor": 0.5})  # kept for its run, in order
            assert until(second, lambda m: m["type"] == "busy")["position"] == 1
            assert until(third, lambda m: m["type"] == "busy")["position"] == 2
            until(second, lambda m: m.get("waiting") == 2)  # told that one more waits
            first.__exit__(None, None, None)
            got = until(second, lambda m: m["type"] not in ("busy", "stats"))
            assert got["type"] == "started" and got["params"]["L"] == SMALL["L"]
            assert until(second, lambda m: m["type"] == "ack" and m["of"] != "start")["of"] == "speed"
            assert until(third, lambda m: m.get("waiting") == 1)["position"] == 1
            assert c.get("/api/health").json()["live"]["threads"] == 1


def test_a_full_line_is_told_busy_and_closed():
    app = create_app(Settings(max_live=1, live_waiting=1, warmup=False))
    with TestClient(app) as c:
        with c.websocket_connect("/ws/live") as first, c.websocket_connect("/ws/live") as second:
            for ws in (first, second):
                assert ws.receive_json()["type"] == "hello"
                start(ws)
            until(first, lambda m: m["type"] == "started")
            assert until(second, lambda m: m["type"] == "busy")["position"] == 1
            with c.websocket_connect("/ws/live") as third:
                assert third.receive_json()["type"] == "hello"
                start(third)
                busy = third.receive_json()
                assert busy["type"] == "busy" and busy["position"] is None
                assert "line is full" in busy["message"]
                assert third.receive()["type"] == "websocket.close"


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        import os
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def test_client_that_stops_reading_does_not_grow_server_memory():
    import websockets.asyncio.client as wsc

    from crackscope.api.testing import running_server

    settings = Settings(max_live=2, warmup=False, frame_rate=120, live_queue=8)
    with running_server(settings) as (url, app):
        async def scenario():
            uri = url.replace("http", "ws") + "/ws/live"
            async with wsc.connect(uri, max_queue=1, max_size=None) as ws:
                await ws.recv()
                await ws.send(json.dumps({"type": "start", "params": {
                    "L": 100, "W": 800, "a0": 200, "eps0": 0.3},
                    "viewport": {"width": 2000, "height": 200, "mode": "window"}}))
                await asyncio.sleep(1.5)  # now read nothing at all
                session = next(iter(app.state.live.sessions))
                # wait until the kernel's socket buffers are full and sending stalls
                sent, deadline = -1, time.monotonic() + 20
                while session.frames_sent != sent and time.monotonic() < deadline:
                    sent = session.frames_sent
                    await asyncio.sleep(1.0)
                rss0, t0, sent0 = _rss_mb(), session.sim.t, session.frames_sent
                samples = []
                for _ in range(8):
                    await asyncio.sleep(0.5)
                    samples.append(session.outbox.pending())
                rss1, t1 = _rss_mb(), session.sim.t
                assert max(s[0] for s in samples) <= settings.live_queue
                assert max(s[2] for s in samples) < 300_000  # at most one frame waits
                assert session.outbox.frames_replaced > 0
                assert session.frames_sent - sent0 < 10  # the socket is blocked
                assert rss1 - rss0 < 40, (rss0, rss1)
                # backpressure: the blocked client's run has (nearly) stopped
                await asyncio.sleep(0.5)
                assert session.sim.t - t1 < 0.2 * max(t1 - t0, 1e-9) + 1e3
                # reading again, the stream resumes
                n = 0
                while n < 5:
                    m = await asyncio.wait_for(ws.recv(), 10)
                    n += isinstance(m, bytes)
        run_async(scenario())


def test_scenes_come_from_the_preset_files_once(client):
    """The page, hello and the sweep jobs see one set of presets: crackscope/scenes/*.json."""
    from crackscope.accuracy import PRESETS
    from crackscope.params import RunParams
    from crackscope.scene import load_preset, preset_names
    from crackscope.sweeps.spec import SWEEPABLE

    body = client.get("/api/scenes").json()
    assert sorted(body["scenes"]) == preset_names()
    assert body["defaults"] == RunParams().model_dump()
    assert body["accuracy"] == list(PRESETS) and body["live_accuracy"] == "preview"
    for name, sc in body["scenes"].items():
        assert sc["params"] == load_preset(name).params.model_dump()
        assert sc["label"] == load_preset(name).title
    with client.websocket_connect("/ws/live") as ws:
        hello = ws.receive_json()
        assert hello["scenes"] == body["scenes"] and hello["accuracy"] == list(PRESETS)
        assert hello["sweepable"] == list(SWEEPABLE)
        ws.send_json({"type": "start", "scene": "nope"})
        err = recv(ws, lambda k, p: k == "error")["error"][-1]["message"]
    assert "'nope'" in err and all(err.count(n) == 1 for n in preset_names()), err


@pytest.mark.parametrize("quant", [0, 1])
def test_frame_round_trip_matches_the_lattice(quant):
    import numpy as np

    from crackscope.api.schemas import Viewport
    from crackscope.observers.frames import encode_frame
    from crackscope.params import RunParams
    from crackscope.stepper import Simulation, Window

    p = RunParams(**SMALL)
    sim = Simulation(p, window=Window(2.0, 1.0))
    sim.advance(max_steps=3000)
    f = decode_frame(encode_frame(sim, Viewport(width=1000, height=1000, mode="window"),
                                  seq=7, quant=quant))
    u = sim.state.u
    assert (f["gx"], f["gy"], f["sx"], f["seq"]) == (u.shape[0], u.shape[1], 1, 7)
    tol = 1e-5 if quant == 0 else f["u_scale"]
    assert np.max(np.abs(f["u"] - u)) <= tol
    broken = sim.state.ws[1:-1, p.crack_row] == 0
    assert np.array_equal(f["stretch"][:, p.crack_row] == 255, broken)
