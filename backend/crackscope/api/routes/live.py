"""WebSocket /ws/live: one client, one live simulation (protocol in ``schemas``).

A presenter may share its session (``{"type": "share"}``: answered with a short code);
``/ws/live?watch=CODE`` then receives the same frames and events without a simulation of
its own, and may not drive it (``watch.py``).  When the presenter leaves, every viewer
is told.  ``livesocket.py`` moves the session's messages to the socket.
"""

from __future__ import annotations

import asyncio
import logging

from fastapi import APIRouter, WebSocket, WebSocketDisconnect
from pydantic import ValidationError

from ...live import LiveSession
from ...live.controls import needs_simulation
from ...live.session import idle_error
from .. import schemas as S
from ..client import limit_key
from ..settings import SettingsDep
from ..presenters import Presence, Presenters, share_message
from ..presenters import shared_again as _shared_again
from ..share import FrameFlow, ShareHub
from ..slots import LiveSlots
from ..waiting import Seat, WaitingLine, place_message, refusal
from .livesocket import (MAX_JSON_DEPTH, POLICY_VIOLATION, call_soon, close_after_outbox, hello,
                         json_depth, message_type, origin_allowed, put, send_outbox)
from .watch import watch

router = APIRouter(tags=["live"])
log = logging.getLogger("crackscope.live")

TRY_AGAIN_LATER = 1013


@router.websocket("/ws/live")
async def live(ws: WebSocket, settings: SettingsDep) -> None:
    if not origin_allowed(ws, settings.allowed_origins):
        log.warning("live connection from origin %r refused", ws.headers.get("origin"))
        await ws.close(code=POLICY_VIOLATION, reason="origin not allowed")  # before accept: 403
        return
    if "watch" in ws.query_params:
        await watch(ws, settings, ws.query_params["watch"])
        return
    slots: LiveSlots = ws.app.state.live
    hub: ShareHub = ws.app.state.shares
    line: WaitingLine = ws.app.state.waiting
    presenters: Presenters = ws.app.state.presenters
    held = presenters.claim(ws.query_params.get("presenter"))  # a presenter coming back
    await ws.accept()
    presence = held or _new_presence(ws, settings)
    session, share, seat, wake = presence.session, presence.share, presence.seat, presence.wake
    client = seat.client
    presenters.attach(presence, ws)
    lost = presence.lost  # done when a later socket with the token takes the run over
    flow = FrameFlow()
    receive: asyncio.Future | None = None
    sender: asyncio.Task | None = None
    try:
        await ws.send_text(hello(settings, resumed=share.code if held else None))
        for text in _shared_again(presence, presenters, hub) if held else ():
            await ws.send_text(text)
        sender = asyncio.create_task(send_outbox(ws, session, wake, share, flow))
        while True:
            if receive is None:
                receive = asyncio.ensure_future(ws.receive())
            timeout = None if session.started or seat.waiting else settings.live_idle_s
            waits = {receive, lost, seat.turned} if seat.waiting else {receive, lost}
            done, _ = await asyncio.wait(waits, timeout=timeout,
                                         return_when=asyncio.FIRST_COMPLETED)
            if lost.done():  # the presenter came back on another socket
                await ws.close(code=1000, reason="the presenter reconnected elsewhere")
                break
            if seat.turned.done() and seat.turned.result() is not None:  # its client's cap
                await _turn_away(ws, session, slots, hub, seat.turned.result())
                break
            if not done:  # no start, and no message for live_idle_s
                await put(session, idle_error(settings.live_idle_s))
                await close_after_outbox(ws, session, "idle", code=1000)
                break
            if receive not in done:
                continue
            msg, receive = receive.result(), None
            if msg["type"] == "websocket.disconnect":
                break
            text = msg.get("text")
            if text is None:
                await put(session, S.Error(message="binary messages are not accepted; "
                                                   "send JSON text tagged by 'type'"))
                continue
            if json_depth(text, MAX_JSON_DEPTH) > MAX_JSON_DEPTH:
                await put(session, S.Error(message=f"message nested deeper than "
                                                   f"{MAX_JSON_DEPTH} levels: refused"))
                await close_after_outbox(ws, session, "message too deeply nested")
                break
            if message_type(text) == "seen":  # the page drew (or dropped) a frame
                flow.ack()
                wake.set()
                continue
            if message_type(text) in ("share", "end_share"):
                await put(session, share_message(presence, presenters, hub, message_type(text)))
                continue
            try:
                parsed = S.CLIENT_MESSAGE.validate_json(text)
            except ValidationError as exc:
                message, detail = S.describe_error(exc)
                kind = message_type(text)
                if kind is not None and kind not in S.CONNECTION_TYPES:
                    message = (f"unknown message type {kind!r}; expected one of "
                               f"{', '.join(S.CONNECTION_TYPES)}")
                await put(session, S.Error(message=message, detail=detail))
                continue
            first_start = False
            if not session.started:  # no simulation thread and no slot (yet)
                if parsed.type == "ping":
                    await put(session, S.Ack(of="ping",
                                             state="waiting" if seat.waiting else "idle"))
                    continue
                why = None if seat.waiting else needs_simulation(parsed.type)
                if why is not None:
                    await put(session, S.Error(message=why))
                    continue
                first_start = parsed.type == "start" and not seat.waiting
            if not session.submit(parsed):  # before a slot: kept for the thread, in order
                await put(session, S.Error(message=(
                    f"more than {settings.live_controls} control messages waiting: this "
                    "client sends faster than its session works (CRACKSCOPE_LIVE_CONTROLS)")))
                await close_after_outbox(ws, session, "too many control messages")
                break
            if first_start:
                refused = line.ask(seat)
                if refused is None:
                    _begin(session, slots, seat)
                elif refused != "line":
                    await _turn_away(ws, session, slots, hub, refused)
                    break
    except WebSocketDisconnect:
        pass
    finally:
        if receive is not None and not receive.done():
            receive.cancel()
        if sender is not None:
            sender.cancel()
            try:
                await sender
            except (asyncio.CancelledError, WebSocketDisconnect, RuntimeError, OSError):
                pass
            except Exception:  # a broken socket while sending: the client has gone
                log.debug("sender ended", exc_info=True)
        # a shared run is held for its presenter's return; any other ends with its socket
        presenters.let_go(presence, ws, "the presenter left: this shared session has ended")


def _new_presence(ws: WebSocket, settings) -> Presence:
    """A fresh session for this socket, with its seat in the line and its (unpublished)
    share; ``finish`` ends all of it."""
    slots: LiveSlots = ws.app.state.live
    hub: ShareHub = ws.app.state.shares
    line: WaitingLine = ws.app.state.waiting
    client = limit_key(ws)
    loop = asyncio.get_running_loop()
    wake = asyncio.Event()
    session = LiveSession(
        frame_rate=settings.frame_rate, queue_limit=settings.live_queue,
        default_accuracy=settings.live_accuracy,
        wake=lambda: call_soon(loop, wake.set),
        control_limit=settings.live_controls, idle_s=settings.live_idle_s,
        max_s=settings.live_max_s, memory_budget=settings.run_memory_budget(),
        nice=settings.live_nice, hold_s=settings.live_hold_s,
        on_exit=lambda: _free_when_ended(loop, session, slots, line, seat))
    seat = Seat(client, begin=lambda: _begin(session, slots, seat),
                tell=lambda place, waiting: session.outbox.put_latest(  # never blocks
                    "busy", place_message(slots, len(hub.shares), place, waiting).model_dump_json()))
    seat.presenter = ws.query_params.get("present") == "1"  # may take a slot kept for presenters
    slots.sessions.add(session)
    share = hub.new(session.want_sizes)  # published (given a code) when the presenter asks

    def finish(why: str) -> None:
        line.leave(seat)
        hub.end(share, S.Ended(message=why).model_dump_json())
        slots.sessions.discard(session)
        session.close()

    presence = Presence(session, share, wake, finish, seat=seat)
    session.kept = lambda: presence.shared  # a shared run never idles out
    return presence


def _begin(session: LiveSession, slots: LiveSlots, seat: Seat) -> None:
    """Start the session's thread on the slot just taken for it."""
    try:
        session.start()
    except RuntimeError:  # no thread could start: the slot is not held
        slots.release(seat.client, seat.presenter)
        raise


def _free_when_ended(loop, session: LiveSession, slots: LiveSlots, line: WaitingLine,
                     seat: Seat) -> None:
    """Called by the session's thread in its last lines: once it has ended, its slot is
    given back and handed to the first in line (so threads never outnumber slots)."""
    def ended() -> None:
        if session.alive:
            loop.call_later(0.002, ended)
            return
        slots.release(seat.client, seat.presenter)
        line.hand_out()

    try:
        loop.call_soon_threadsafe(ended)
    except RuntimeError:  # the event loop has closed: the server has stopped
        slots.release(seat.client, seat.presenter)


async def _turn_away(ws: WebSocket, session: LiveSession, slots: LiveSlots, hub: ShareHub,
                     refused: str) -> None:
    await put(session, refusal(slots, len(hub.shares), refused))
    await close_after_outbox(ws, session, "busy", code=TRY_AGAIN_LATER)


