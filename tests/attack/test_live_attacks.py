"""Attack: WebSocket clients that flood, stop reading, storm the slots, idle, come from a
foreign page, or send messages built to break the parser.  Real server processes, real
``websockets`` clients."""

from __future__ import annotations

import asyncio
import json
import threading
import time

import httpx
import pytest
import websockets
from attackhelpers import rss_mb, run_async, running, wait_until
from websockets.asyncio.client import connect

pytestmark = pytest.mark.timeout(240)

RUN = {"L": 100, "W": 800, "a0": 200, "eps0": 0.3}
BIG_VIEW = {"width": 2000, "height": 200, "mode": "window"}


def ws_url(srv) -> str:
    return srv.url.replace("http", "ws") + "/ws/live"


def health(srv) -> dict:
    return httpx.get(srv.url + "/api/health", timeout=10).json()


async def until_type(ws, kind: str, limit: float = 30.0) -> dict:
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        m = await asyncio.wait_for(ws.recv(), limit)
        if isinstance(m, str) and json.loads(m)["type"] == kind:
            return json.loads(m)
    raise AssertionError(f"no {kind!r} within {limit} s")


async def close_code(ws, limit: float = 30.0) -> int:
    """Read (and drop) everything until the server's close frame; its code."""
    try:
        while True:
            await asyncio.wait_for(ws.recv(), limit)
    except websockets.ConnectionClosed as exc:
        return exc.rcvd.code if exc.rcvd else -1


def test_non_reading_flooder_is_bounded_then_closed(tmp_path):
    env = {"CRACKSCOPE_MAX_LIVE": "2", "CRACKSCOPE_FRAME_RATE": "120",
           "CRACKSCOPE_LIVE_CONTROLS": "64", "CRACKSCOPE_WARMUP": "1"}
    with running(tmp_path, env) as srv:
        async def scenario():
            async with connect(ws_url(srv), max_queue=1, max_size=None) as ws:
                await until_type(ws, "hello")
                await ws.send(json.dumps({"type": "start", "params": RUN, "viewport": BIG_VIEW}))
                await until_type(ws, "started")
                await asyncio.sleep(3.0)  # read nothing from here: the server's sends stall
                rss0 = rss_mb(srv.proc.pid)
                for i in range(20_000):  # coalesced: only the latest strain waits
                    await ws.send(json.dumps({"type": "set_eps0", "eps0": 0.2 + 1e-6 * i}))
                rss1 = rss_mb(srv.proc.pid)
                sent, closed = 0, False
                try:
                    for _ in range(20_000):  # each takes a place: over the limit, 1008
                        await ws.send('{"type": "ping"}')
                        sent += 1
                except websockets.ConnectionClosed:
                    closed = True
                rss2 = rss_mb(srv.proc.pid)
                code = await close_code(ws)
                return rss0, rss1, rss2, sent, closed, code
        rss0, rss1, rss2, sent, closed, code = run_async(scenario())
        print(f"RSS {rss0:.0f} -> {rss1:.0f} MiB after 20000 set_eps0, {rss2:.0f} MiB after "
              f"{sent} pings; close code {code}")
        assert rss1 - rss0 < 50 and rss2 - rss0 < 50
        assert code == 1008
        wait_until(lambda: health(srv)["live"]["threads"] == 0, 10)
        assert health(srv)["live"]["active"] == 0


def test_connect_start_close_storms_never_exceed_the_cap(tmp_path):
    env = {"CRACKSCOPE_MAX_LIVE": "2", "CRACKSCOPE_MAX_LIVE_PER_CLIENT": "100"}
    with running(tmp_path, env) as srv:
        peak, stop = [0, 0, 0], threading.Event()

        def watch():
            with httpx.Client(base_url=srv.url, timeout=10) as c:
                while not stop.is_set():
                    h = c.get("/api/health").json()["live"]
                    peak[0] = max(peak[0], h["threads"])
                    peak[1] = max(peak[1], h["active"])
                    peak[2] = max(peak[2], h["waiting"])
                    time.sleep(0.01)

        async def one(i):
            try:
                async with connect(ws_url(srv)) as ws:
                    if i % 5 == 4:  # connects and never starts
                        await asyncio.sleep(0.2)
                        return
                    for _ in range(5):  # over the cap: in line, the starts kept for its turn
                        await ws.send(json.dumps({"type": "start", "params": RUN}))
                    if i % 3 == 0:
                        await asyncio.sleep(0.2)
            except (websockets.ConnectionClosed, websockets.InvalidStatus, OSError):
                pass

        async def storms():
            for _ in range(6):
                await asyncio.gather(*(one(i) for i in range(25)))

        w = threading.Thread(target=watch, daemon=True)
        w.start()
        run_async(storms())
        settle = wait_until(lambda: health(srv)["live"]["threads"] == 0, 10)
        stop.set()
        w.join(5)
        print(f"150 clients (120 x 5 starts, 30 never starting): peak {peak[0]} threads, "
              f"{peak[1]} slots (cap 2), up to {peak[2]} in line; "
              f"all gone {settle:.2f} s after the last close")
        assert peak[0] <= 2 and peak[1] <= 2
        h = health(srv)["live"]
        assert h["active"] == 0 and h["waiting"] == 0


def test_connections_without_start_hold_no_slot_and_idle_sessions_free_theirs(tmp_path):
    """Cap-many connections that never send ``start`` do not delay a third client's run;
    they are closed after the idle limit.  Two runs left paused fill the cap; a third
    client waits in line and starts by itself when the idle limit ends one of them."""
    env = {"CRACKSCOPE_MAX_LIVE": "2", "CRACKSCOPE_LIVE_IDLE_S": "1.5",
           "CRACKSCOPE_MAX_LIVE_PER_CLIENT": "10"}
    with running(tmp_path, env) as srv:
        async def scenario():
            idle = [await connect(ws_url(srv)) for _ in range(2)]
            for ws in idle:
                await until_type(ws, "hello")
            hello_at = time.monotonic()
            async with connect(ws_url(srv)) as c:
                await until_type(c, "hello")
                t0 = time.monotonic()
                await c.send(json.dumps({"type": "start", "params": RUN, "paused": True}))
                first = json.loads(await c.recv())
                ran_after = time.monotonic() - t0
            codes = await asyncio.gather(*(close_code(ws) for ws in idle))
            closed_after = time.monotonic() - hello_at
            paused = [await connect(ws_url(srv)) for _ in range(2)]
            for ws in paused:
                await until_type(ws, "hello")
                await ws.send(json.dumps({"type": "start", "params": RUN, "paused": True}))
                await until_type(ws, "started")
            async with connect(ws_url(srv)) as late:
                await until_type(late, "hello")
                await late.send(json.dumps({"type": "start", "params": RUN}))
                busy = await until_type(late, "busy")
                t0 = time.monotonic()
                started = await until_type(late, "started", 10)
                joined_after = time.monotonic() - t0
                h = health(srv)["live"]
            paused_codes = await asyncio.gather(*(close_code(ws) for ws in paused))
            return first, ran_after, codes, closed_after, busy, started, joined_after, h, \
                paused_codes
        (first, ran_after, codes, closed_after, busy, started, joined_after, h,
         paused_codes) = run_async(scenario())
        print(f"with 2 connections that never start (cap 2), a third start answered in "
              f"{ran_after * 1000:.0f} ms; the idle ones closed {closed_after:.2f} s after hello "
              f"(limit 1.5 s); behind 2 paused runs a client waited {joined_after:.2f} s in "
              "line and started by itself")
        assert first["type"] == "started" and ran_after < 2.0
        assert codes == [1000, 1000] and closed_after < 4.0
        assert (busy["position"], busy["waiting"]) == (1, 1)
        assert started["type"] == "started" and joined_after < 4.0
        assert h["threads"] <= 2 and h["active"] <= 2
        assert paused_codes == [1000, 1000]  # the idle limit ended both paused runs


def masked_frames(payload: bytes, total: int) -> bytes:
    """``total`` bytes of text frames a client may send (masked with a zero key)."""
    frame = b"\x81" + bytes([0x80 | len(payload)]) + b"\x00\x00\x00\x00" + payload
    return frame * (total // len(frame))


@pytest.mark.slow
@pytest.mark.parametrize("payload", [b"", b'{"type":"ping"}'], ids=["empty", "ping"])
def test_many_clients_flooding_small_messages_without_reading_are_bounded(tmp_path, payload):
    """40 connections each write 4 MiB of the smallest messages at once (6-byte empty
    frames, 21-byte pings) and read nothing.  uvicorn alone parsed each socket read
    (256 KB) into queued messages, some 4 MiB per connection of empty ones; the server
    holds a read as bytes and parses it as its handler takes messages
    (``api/wsprotocol.py``), so it grows by far less than a read per connection."""
    clients = 40
    with running(tmp_path, {"CRACKSCOPE_MAX_LIVE": "2"}) as srv:
        async def scenario():
            socks = [await connect(ws_url(srv), max_queue=1) for _ in range(clients)]
            for ws in socks:
                await until_type(ws, "hello")
            rss0 = peak = rss_mb(srv.proc.pid)
            blob = masked_frames(payload, 4 << 20)
            for ws in socks:
                ws.transport.write(blob)
            for _ in range(24):
                await asyncio.sleep(0.25)
                peak = max(peak, rss_mb(srv.proc.pid))
            unsent = [ws.transport.get_write_buffer_size() for ws in socks]
            async with connect(ws_url(srv)) as fresh:  # the server still serves others
                await until_type(fresh, "hello")
                await fresh.send('{"type": "ping"}')
                ack = await until_type(fresh, "ack", 10)
            for ws in socks:
                ws.transport.abort()
            return rss0, peak, unsent, ack
        rss0, peak, unsent, ack = run_async(scenario())
        print(f"{clients} non-reading clients wrote 4 MiB each of {len(payload) + 6}-byte "
              f"messages ({min(unsent) / 2**20:.1f}-{max(unsent) / 2**20:.1f} MiB of it "
              f"still unsent in each client); server RSS {rss0:.0f} -> peak {peak:.0f} MiB")
        assert peak - rss0 < 40  # one read of parsed empty messages each: about 160 MiB
        assert ack["of"] == "ping" and health(srv)["status"] == "ok"


def test_max_duration_pauses_the_run(tmp_path):
    env = {"CRACKSCOPE_LIVE_MAX_S": "1.0", "CRACKSCOPE_WARMUP": "1"}
    with running(tmp_path, env) as srv:
        async def scenario():
            async with connect(ws_url(srv)) as ws:
                await until_type(ws, "hello")
                await ws.send(json.dumps({"type": "start", "params": RUN}))
                await until_type(ws, "started")
                err = await until_type(ws, "error", 10)
                for _ in range(20):  # a stats message made before the pause may come first
                    stats = await until_type(ws, "stats", 5)
                    if stats["state"] == "paused":
                        break
                t0 = stats["t"]
                await asyncio.sleep(0.5)
                later = await until_type(ws, "stats", 5)
                return err, stats, later["t"] - t0
        err, stats, advanced = run_async(scenario())
        assert "maximum of 1 s" in err["message"] and stats["state"] == "paused"
        assert advanced == 0.0  # paused: the clock of the simulation stands


def test_foreign_origin_refused_and_trusted_hosts(tmp_path):
    env = {"CRACKSCOPE_ALLOWED_ORIGINS": '["http://lab.example"]',
           "CRACKSCOPE_TRUSTED_HOSTS": '["127.0.0.1", "localhost"]'}
    with running(tmp_path, env) as srv:
        async def scenario():
            with pytest.raises(websockets.InvalidStatus) as exc:
                await connect(ws_url(srv), origin="http://evil.example")
            assert exc.value.response.status_code == 403
            for origin in (srv.url, "http://lab.example"):
                async with connect(ws_url(srv), origin=origin) as ws:
                    assert (await until_type(ws, "hello"))["type"] == "hello"
        run_async(scenario())
        r = httpx.get(srv.url + "/api/health", headers={"Host": "attacker.example"})
        assert r.status_code == 400
        assert httpx.get(srv.url + "/api/health").status_code == 200


def test_parser_attacks_get_clean_answers(tmp_path):
    with running(tmp_path, {"CRACKSCOPE_MEMORY_BUDGET": str(2 * 2**30)}) as srv:
        messages = []

        async def scenario():
            async with connect(ws_url(srv)) as ws:
                await until_type(ws, "hello")
                for params in ('{"L": Infinity}', '{"a0": Infinity}', '{"d": 1e308}',
                               '{"E": 1e308}', '{"L": 4000, "W": 1400, "a0": 10}'):
                    await ws.send('{"type": "start", "accuracy": "precise", "params": %s}'
                                  % params)
                    err = await until_type(ws, "error")
                    assert "internal error" not in err["message"], err
                    messages.append(err["message"])
                await ws.send('{"type": "ping"}')
                assert (await until_type(ws, "ack"))["of"] == "ping"  # still answering
            async with connect(ws_url(srv)) as ws:
                await until_type(ws, "hello")
                await ws.send('{"type": "start", "params": ' + "[" * 30_000 + "]" * 30_000
                              + "}")  # 60 kB: under the message cap, 30,000 levels deep
                err = await until_type(ws, "error")
                code = await close_code(ws)
            async with connect(ws_url(srv), max_size=None) as ws:
                await until_type(ws, "hello")
                await ws.send('{"type": "ping", "id": "' + "x" * 100_000 + '"}')
                too_big = await close_code(ws)
            return err, code, too_big
        err, code, too_big = run_async(scenario())
        assert "nested" in err["message"] and code == 1008
        assert too_big == 1009  # over the 64 KiB message cap: closed by the protocol layer
        assert health(srv)["status"] == "ok"
        assert "GiB" in messages[-1] and "memory budget" in messages[-1]


def test_a_session_that_dies_tells_its_client_and_frees_its_slot(monkeypatch):
    """Fault injection: the simulation thread raises in the middle of a run (what a
    LinAlgError in a fit once did); the client hears why, the socket closes with 1011
    and the slot is free again."""
    from starlette.testclient import TestClient

    from crackscope.api import create_app
    from crackscope.api.settings import Settings
    from crackscope.stepper import Simulation

    real = Simulation.advance
    calls = [0]

    def failing(self, **kw):
        calls[0] += 1
        if calls[0] > 20:
            raise RuntimeError("injected failure")
        return real(self, **kw)

    monkeypatch.setattr(Simulation, "advance", failing)
    app = create_app(Settings(max_live=1, warmup=False))
    with TestClient(app) as c:
        with c.websocket_connect("/ws/live") as ws:
            assert ws.receive_json()["type"] == "hello"
            ws.send_json({"type": "start", "params": {"L": 20, "W": 80, "a0": 20}})
            got = []
            while True:
                m = ws.receive()
                if m["type"] == "websocket.close":
                    break
                if m.get("text"):
                    got.append(json.loads(m["text"]))
            assert m["code"] == 1011
            assert any(g["type"] == "error" and "injected failure" in g["message"] for g in got)
        wait_until(lambda: c.get("/api/health").json()["live"]["active"] == 0, 5)
        monkeypatch.setattr(Simulation, "advance", real)
        with c.websocket_connect("/ws/live") as ws:  # the one slot is free again
            assert ws.receive_json()["type"] == "hello"
            ws.send_json({"type": "start", "params": {"L": 20, "W": 80, "a0": 20}})
            assert ws.receive_json()["type"] == "started"


def test_per_client_live_cap(tmp_path):
    env = {"CRACKSCOPE_MAX_LIVE": "4", "CRACKSCOPE_MAX_LIVE_PER_CLIENT": "2"}
    with running(tmp_path, env) as srv:
        async def scenario():
            me = {"X-Crackscope-Client": "alice-browser-1"}
            a = await connect(ws_url(srv), additional_headers=me)
            b = await connect(ws_url(srv), additional_headers=me)
            for ws in (a, b):  # a slot is taken by a start, not by a connection
                await until_type(ws, "hello")
                await ws.send(json.dumps({"type": "start", "params": RUN, "paused": True}))
                await until_type(ws, "started")
            async with connect(ws_url(srv), additional_headers=me) as third:
                await until_type(third, "hello")  # connecting takes no slot: starting does
                await third.send(json.dumps({"type": "start", "params": RUN}))
                busy = await until_type(third, "busy")
                code = await close_code(third)
            other_id = {"X-Crackscope-Client": "bob-browser-1"}
            async with connect(ws_url(srv), additional_headers=other_id) as other:
                hello = await until_type(other, "hello")
            await a.close()
            await b.close()
            return busy, code, hello
        busy, code, hello = run_async(scenario())
        assert "CRACKSCOPE_MAX_LIVE_PER_CLIENT" in busy["message"] and code == 1013
        assert hello["type"] == "hello"
