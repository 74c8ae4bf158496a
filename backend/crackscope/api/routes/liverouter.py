"""A presenter connection's receive loop (``receive_loop``: read, check, time out) and its
message router (``route``: connection messages, validation, what needs a simulation, the
first ``start`` and its slot), each given the connection (``live.LiveConnection``, which
imports this module).  Each returns when the connection is to end; its owner
(``live.LiveConnection.serve``) then ends the sender too."""

from __future__ import annotations

import asyncio
import time

from pydantic import ValidationError

from ...live.controls import needs_simulation
from ...live.session import idle_error
from .. import schemas as S
from ..presenters import share_message, shared_again
from ..waiting import refusal
from .livesocket import MAX_JSON_DEPTH, close_after_outbox, hello, json_depth, message_type, put

TRY_AGAIN_LATER = 1013


def _deadline(conn) -> float | None:
    """When the connection ends if nothing changes: before its first ``start`` it has
    ``live_idle_s`` from its opening to send one (pings and shares do not extend it), in
    line ``live_wait_s`` from joining; with a simulation, none (the session's own rules)."""
    if conn.seat.waiting:
        return conn.seat.joined + conn.settings.live_wait_s
    if not conn.session.started:
        return conn.opened + conn.settings.live_idle_s
    return None


async def _next_message(conn) -> dict | str:
    """The next message, or why the connection ends without one: ``"idle"`` (its deadline
    passed), ``"turned"`` (the line turned it away)."""
    receive = asyncio.ensure_future(conn.ws.receive())
    try:
        while True:
            due = _deadline(conn)
            waits = {receive, conn.seat.turned} if conn.seat.waiting else {receive}
            timeout = None if due is None else max(0.0, due - time.monotonic())
            done, _ = await asyncio.wait(waits, timeout=timeout,
                                         return_when=asyncio.FIRST_COMPLETED)
            if receive in done:
                return receive.result()
            if conn.seat.turned.done() and conn.seat.turned.result() is not None:
                return "turned"
            if not done:
                return "idle"
    finally:
        receive.cancel()  # owned here: never left behind


async def receive_loop(conn) -> None:
    session, room = conn.session, conn.room
    await conn.ws.send_text(hello(conn.settings, resumed=conn.share.code if conn.resumed else None))
    for text in shared_again(conn.presence, conn.presenters, conn.hub) if conn.resumed else ():
        await conn.ws.send_text(text)
    while True:
        msg = await _next_message(conn)
        if msg == "turned":
            return await turn_away(conn, conn.seat.turned.result())
        if msg == "idle":
            if conn.seat.waiting:
                return await turn_away(conn, "waited")
            await put(session, idle_error(conn.settings.live_idle_s), room)
            return await close_after_outbox(conn.ws, session, "idle", code=1000)
        if msg["type"] == "websocket.disconnect":
            return
        text = msg.get("text")
        if text is None:
            await put(session, S.Error(message="binary messages are not accepted; "
                                               "send JSON text tagged by 'type'"), room)
            continue
        if json_depth(text, MAX_JSON_DEPTH) > MAX_JSON_DEPTH:
            await put(session, S.Error(message=f"message nested deeper than "
                                               f"{MAX_JSON_DEPTH} levels: refused"), room)
            return await close_after_outbox(conn.ws, session, "message too deeply nested")
        if not await route(conn, text):
            return


async def route(conn, text: str) -> bool:
    """Act on one message; False when the connection is to end."""
    session, room, kind = conn.session, conn.room, message_type(text)
    if kind == "seen":  # the page drew (or dropped) a frame
        conn.flow.ack()
        conn.wake.set()
        return True
    if kind in ("share", "end_share"):
        await put(session, share_message(conn.presence, conn.presenters, conn.hub, kind,
                                         owner=conn.client), room)
        return True
    try:
        parsed = S.CLIENT_MESSAGE.validate_json(text)
    except ValidationError as exc:
        message, detail = S.describe_error(exc)
        if kind is not None and kind not in S.CONNECTION_TYPES:
            message = (f"unknown message type {kind!r}; expected one of "
                       f"{', '.join(S.CONNECTION_TYPES)}")
        await put(session, S.Error(message=message, detail=detail), room)
        return True
    first_start = False
    if not session.started:  # no simulation thread and no slot (yet)
        if parsed.type == "ping":
            await put(session, S.Ack(of="ping", state="waiting" if conn.seat.waiting
                                     else "idle"), room)
            return True
        why = None if conn.seat.waiting else needs_simulation(parsed.type)
        if why is not None:
            await put(session, S.Error(message=why), room)
            return True
        first_start = parsed.type == "start" and not conn.seat.waiting
    if not session.submit(parsed):  # before a slot: kept for the thread, in order
        await put(session, S.Error(message=(
            f"more than {conn.settings.live_controls} control messages waiting: this "
            "client sends faster than its session works (CRACKSCOPE_LIVE_CONTROLS)")), room)
        await close_after_outbox(conn.ws, session, "too many control messages")
        return False
    if first_start:
        refused = conn.line.ask(conn.seat)
        if refused is None:
            conn.begin()
        elif refused != "line":
            await turn_away(conn, refused)
            return False
    return True


async def turn_away(conn, refused: str) -> None:
    await put(conn.session, refusal(conn.slots, len(conn.hub.shares), refused), conn.room)
    await close_after_outbox(conn.ws, conn.session, "busy", code=TRY_AGAIN_LATER)
