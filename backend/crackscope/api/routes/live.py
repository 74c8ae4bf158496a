"""WebSocket /ws/live: one client, one live simulation (protocol in ``schemas``).

A presenter may share its session (``{"type": "share"}``: answered with a short code);
``/ws/live?watch=CODE`` then receives the same frames and events without a simulation of
its own, and may not drive it.  When the presenter leaves, every viewer is told.
"""

from __future__ import annotations

import asyncio
import json
import logging

from fastapi import APIRouter, WebSocket, WebSocketDisconnect
from pydantic import ValidationError

from ...accuracy import PRESETS
from ...live import LiveSession
from ...live.controls import needs_simulation
from ...live.session import idle_error
from ...observers.frames import size_bucket
from ...scene import preset_catalog
from ...sweeps.spec import SWEEPABLE
from .. import schemas as S
from ..client import limit_key
from ..settings import SettingsDep
from ..share import FrameFlow, Share, ShareHub, Viewer
from ..slots import LiveSlots
from ..waiting import Seat, WaitingLine, place_message, refusal
from .jobs import kernels_loaded

router = APIRouter(tags=["live"])
log = logging.getLogger("crackscope.live")

#: Nesting of a control message's JSON beyond which it is refused (and the socket closed).
MAX_JSON_DEPTH = 32
POLICY_VIOLATION = 1008
TRY_AGAIN_LATER = 1013


async def _sender(ws: WebSocket, session: LiveSession, wake: asyncio.Event,
                  share: Share, flow: FrameFlow) -> None:
    """Move the outbox to the socket and through its share (to its viewers, if it is
    published); a page that has not drawn its last frames (``flow``) gets no new frame
    made (``Outbox.frame_wanted``) unless viewers watch, and a slow socket makes frames
    replace each other.  Once the session's thread has ended (idle,
    failed), send what it left and close."""
    frame = None
    while True:
        await wake.wait()
        wake.clear()
        ended = session.ended
        if ended is not None:
            await asyncio.to_thread(session.join, 2.0)  # it is in its last lines
        for kind, payload in session.outbox.take():
            if kind == "bytes":
                share.relay_frame(payload)
                frame = payload
            elif kind == "sized":
                share.relay_sized(payload)
            else:
                share.relay_text(payload)
                await ws.send_text(payload)
        if frame is not None and flow.may_send():
            flow.sent()
            await ws.send_bytes(frame)
            session.frames_sent += 1
            session.bytes_sent += len(frame)
            frame = None
        # the next frame is made once it can go at once (to the page or to viewers)
        session.outbox.frame_wanted = frame is None and flow.may_send() or bool(share.viewers)
        if ended is not None:
            await ws.close(code=1011 if ended == "failed" else 1000, reason=f"session {ended}")
            return


async def _close_after_outbox(ws: WebSocket, session: LiveSession, reason: str,
                              code: int = POLICY_VIOLATION) -> None:
    """Send what waits (the message saying why), then close (policy violation by default)."""
    for kind, payload in session.outbox.take():
        if kind == "text":
            await ws.send_text(payload)
    await ws.close(code=code, reason=reason)


def origin_allowed(ws: WebSocket, allowed: list[str]) -> bool:
    """Same origin (the Origin header names this Host), or one of ``allowed``; a client
    that sends no Origin (not a browser) is let in."""
    origin = ws.headers.get("origin")
    if origin is None:
        return True
    host = ws.headers.get("host", "")
    return origin in allowed or origin in (f"http://{host}", f"https://{host}")


def json_depth(text: str, limit: int) -> int:
    """Nesting depth of a JSON text, counted up to ``limit + 1`` (brackets in strings too:
    an over-count only refuses a message that is odd anyway)."""
    depth = deepest = 0
    for ch in text:
        if ch in "[{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > limit:
                    break
        elif ch in "]}":
            depth -= 1
    return deepest


async def _put(session: LiveSession, msg) -> None:
    """Queue a must-arrive message from the event loop without blocking it."""
    while not session.outbox.has_room() and not session.outbox.closed:
        await asyncio.sleep(0.01)
    session.outbox.put_must(msg.model_dump_json(), block=False)


def _hello(settings, watching: str | None = None) -> str:
    return S.Hello(frame_rate=settings.frame_rate, scenes=preset_catalog(),
                   accuracy=list(PRESETS), sweepable=list(SWEEPABLE),
                   watching=watching, kernels_ready=kernels_loaded()).model_dump_json()


def _kind(text: str) -> str | None:
    try:
        kind = json.loads(text).get("type")
    except (ValueError, AttributeError, RecursionError):
        return None
    return kind if isinstance(kind, str) else None


@router.websocket("/ws/live")
async def live(ws: WebSocket, settings: SettingsDep) -> None:
    if not origin_allowed(ws, settings.allowed_origins):
        log.warning("live connection from origin %r refused", ws.headers.get("origin"))
        await ws.close(code=POLICY_VIOLATION, reason="origin not allowed")  # before accept: 403
        return
    if "watch" in ws.query_params:
        await _watch(ws, settings, ws.query_params["watch"])
        return
    slots: LiveSlots = ws.app.state.live
    hub: ShareHub = ws.app.state.shares
    line: WaitingLine = ws.app.state.waiting
    await ws.accept()
    client = limit_key(ws)
    loop = asyncio.get_running_loop()
    wake = asyncio.Event()
    session = LiveSession(
        frame_rate=settings.frame_rate, queue_limit=settings.live_queue,
        default_accuracy=settings.live_accuracy,
        wake=lambda: _call_soon(loop, wake.set),
        control_limit=settings.live_controls, idle_s=settings.live_idle_s,
        max_s=settings.live_max_s, memory_budget=settings.run_memory_budget(),
        nice=settings.live_nice, hold_s=settings.live_hold_s,
        on_exit=lambda: _free_when_ended(loop, session, slots, line, client))
    seat = Seat(client, begin=lambda: _begin(session, slots, client),
                tell=lambda place, waiting: session.outbox.put_latest(  # never blocks
                    "busy", place_message(slots, len(hub.shares), place, waiting).model_dump_json()))
    slots.sessions.add(session)
    share = hub.new(session.want_sizes)  # published (given a code) when the presenter asks
    flow = FrameFlow()
    sender = asyncio.create_task(_sender(ws, session, wake, share, flow))
    receive: asyncio.Future | None = None
    try:
        await ws.send_text(_hello(settings))
        while True:
            if receive is None:
                receive = asyncio.ensure_future(ws.receive())
            timeout = None if session.started or seat.waiting else settings.live_idle_s
            done, _ = await asyncio.wait({receive, seat.turned} if seat.waiting else {receive},
                                         timeout=timeout, return_when=asyncio.FIRST_COMPLETED)
            if seat.turned.done() and seat.turned.result() is not None:  # its client's cap
                await _turn_away(ws, session, slots, hub, seat.turned.result())
                break
            if not done:  # no start, and no message for live_idle_s
                await _put(session, idle_error(settings.live_idle_s))
                await _close_after_outbox(ws, session, "idle", code=1000)
                break
            if receive not in done:
                continue
            msg, receive = receive.result(), None
            if msg["type"] == "websocket.disconnect":
                break
            text = msg.get("text")
            if text is None:
                await _put(session, S.Error(message="binary messages are not accepted; "
                                                    "send JSON text tagged by 'type'"))
                continue
            if json_depth(text, MAX_JSON_DEPTH) > MAX_JSON_DEPTH:
                await _put(session, S.Error(message=f"message nested deeper than "
                                                    f"{MAX_JSON_DEPTH} levels: refused"))
                await _close_after_outbox(ws, session, "message too deeply nested")
                break
            if _kind(text) == "seen":  # the page drew (or dropped) a frame
                flow.ack()
                wake.set()
                continue
            if _kind(text) == "share":
                if hub.publish(share):
                    await _put(session, S.Shared(code=share.code, max_viewers=hub.max_viewers))
                else:
                    await _put(session, S.Error(message=(
                        f"all {hub.max_shares} shared sessions of this server are in use")))
                continue
            try:
                parsed = S.CLIENT_MESSAGE.validate_json(text)
            except ValidationError as exc:
                message, detail = S.describe_error(exc)
                kind = _kind(text)
                if kind is not None and kind not in S.CONNECTION_TYPES:
                    message = (f"unknown message type {kind!r}; expected one of "
                               f"{', '.join(S.CONNECTION_TYPES)}")
                await _put(session, S.Error(message=message, detail=detail))
                continue
            first_start = False
            if not session.started:  # no simulation thread and no slot (yet)
                if parsed.type == "ping":
                    await _put(session, S.Ack(of="ping",
                                              state="waiting" if seat.waiting else "idle"))
                    continue
                why = None if seat.waiting else needs_simulation(parsed.type)
                if why is not None:
                    await _put(session, S.Error(message=why))
                    continue
                first_start = parsed.type == "start" and not seat.waiting
            if not session.submit(parsed):  # before a slot: kept for the thread, in order
                await _put(session, S.Error(message=(
                    f"more than {settings.live_controls} control messages waiting: this "
                    "client sends faster than its session works (CRACKSCOPE_LIVE_CONTROLS)")))
                await _close_after_outbox(ws, session, "too many control messages")
                break
            if first_start:
                refused = line.ask(seat)
                if refused is None:
                    _begin(session, slots, client)
                elif refused != "line":
                    await _turn_away(ws, session, slots, hub, refused)
                    break
    except WebSocketDisconnect:
        pass
    finally:
        if receive is not None and not receive.done():
            receive.cancel()
        line.leave(seat)
        hub.end(share, S.Ended(message=(
            "the presenter left: this shared session has ended")).model_dump_json())
        slots.sessions.discard(session)
        session.close()
        sender.cancel()
        try:
            await sender
        except (asyncio.CancelledError, WebSocketDisconnect, RuntimeError, OSError):
            pass
        except Exception:  # a broken socket while sending: the client has gone
            log.debug("sender ended", exc_info=True)


def _call_soon(loop: asyncio.AbstractEventLoop, fn) -> None:
    """``fn`` on the event loop, from any thread; nothing once the loop has closed (a
    session's last lines may run after the server stopped)."""
    try:
        loop.call_soon_threadsafe(fn)
    except RuntimeError:
        pass


def _begin(session: LiveSession, slots: LiveSlots, client: str) -> None:
    """Start the session's thread on the slot just taken for it."""
    try:
        session.start()
    except RuntimeError:  # no thread could start: the slot is not held
        slots.release(client)
        raise


def _free_when_ended(loop, session: LiveSession, slots: LiveSlots, line: WaitingLine,
                     client: str) -> None:
    """Called by the session's thread in its last lines: once it has ended, its slot is
    given back and handed to the first in line (so threads never outnumber slots)."""
    def ended() -> None:
        if session.alive:
            loop.call_later(0.002, ended)
            return
        slots.release(client)
        line.hand_out()

    try:
        loop.call_soon_threadsafe(ended)
    except RuntimeError:  # the event loop has closed: the server has stopped
        slots.release(client)


async def _turn_away(ws: WebSocket, session: LiveSession, slots: LiveSlots, hub: ShareHub,
                     refused: str) -> None:
    await _put(session, refusal(slots, len(hub.shares), refused))
    await _close_after_outbox(ws, session, "busy", code=TRY_AGAIN_LATER)


async def _watch(ws: WebSocket, settings, code: str) -> None:
    """A viewer: the shared session's frames and events, no slot, no driving."""
    hub: ShareHub = ws.app.state.shares
    await ws.accept()
    share = hub.get(code)
    viewer = Viewer(ws.send_text, ws.send_bytes, limit=settings.live_queue * 4)
    if share is None or not share.add(viewer):
        why = (f"no shared session {code!r} (it may have ended)" if share is None else
               f"shared session {share.code} has its {share.max_viewers} viewers already")
        await ws.send_text(S.Ended(message=why).model_dump_json())
        await ws.close(code=4404, reason="no such session")
        return
    await ws.send_text(_hello(settings, watching=share.code))
    task = asyncio.create_task(viewer.run())
    refusal = S.Error(message=(f"this page watches shared session {share.code}: only its "
                               "presenter drives it")).model_dump_json()
    try:
        while not task.done():
            receive = asyncio.ensure_future(ws.receive())
            done, _ = await asyncio.wait({receive, task}, return_when=asyncio.FIRST_COMPLETED)
            if receive not in done:
                receive.cancel()
                break
            msg = receive.result()
            if msg["type"] == "websocket.disconnect":
                break
            text = msg.get("text") or ""
            kind = _kind(text)
            if kind == "seen":
                viewer.ack()
            elif kind == "view":  # its canvas: frames of its size bucket from now on
                try:
                    vp = S.SetView.model_validate_json(text)
                    share.set_size(viewer, size_bucket(vp.width, vp.height))
                except ValidationError as exc:
                    viewer.push_text(S.Error(message=S.describe_error(exc)[0]).model_dump_json())
            elif kind != "ping":
                viewer.push_text(refusal)
    except WebSocketDisconnect:
        pass
    finally:
        share.discard(viewer)
        viewer.close()
        if not task.done():
            task.cancel()
        try:
            await task
        except (asyncio.CancelledError, WebSocketDisconnect, RuntimeError, OSError):
            pass
        except Exception:
            log.debug("viewer ended", exc_info=True)
        if viewer.overflowed or share.ended:
            try:
                await ws.close(code=1000 if share.ended else 1008)
            except (RuntimeError, OSError):
                pass
