"""WebSocket /ws/live: one client, one live simulation (protocol in ``schemas``)."""

from __future__ import annotations

import asyncio
import json
import logging

from fastapi import APIRouter, WebSocket, WebSocketDisconnect
from pydantic import ValidationError

from ...accuracy import PRESETS
from ...live import LiveSession
from ...scene import preset_catalog
from ...sweeps.spec import SWEEPABLE
from .. import schemas as S
from ..settings import SettingsDep
from ..slots import LiveSlots

router = APIRouter(tags=["live"])
log = logging.getLogger("crackscope.live")


async def _sender(ws: WebSocket, session: LiveSession, wake: asyncio.Event) -> None:
    """Move the outbox to the socket; a slow socket makes frames replace each other."""
    while True:
        await wake.wait()
        wake.clear()
        for kind, payload in session.outbox.take():
            if kind == "bytes":
                await ws.send_bytes(payload)
                session.frames_sent += 1
                session.bytes_sent += len(payload)
            else:
                await ws.send_text(payload)


async def _put(session: LiveSession, msg) -> None:
    """Queue a must-arrive message from the event loop without blocking it."""
    while not session.outbox.has_room() and not session.outbox.closed:
        await asyncio.sleep(0.01)
    session.outbox.put_must(msg.model_dump_json(), block=False)


@router.websocket("/ws/live")
async def live(ws: WebSocket, settings: SettingsDep) -> None:
    slots: LiveSlots = ws.app.state.live
    await ws.accept()
    if not slots.acquire():
        await ws.send_text(S.Busy(
            message=(f"all {slots.max_live} live simulations are in use; "
                     "try again when one is free"), max_live=slots.max_live).model_dump_json())
        await ws.close(code=1013, reason="busy")
        return
    loop = asyncio.get_running_loop()
    wake = asyncio.Event()
    session = LiveSession(
        frame_rate=settings.frame_rate, queue_limit=settings.live_queue,
        default_accuracy=settings.live_accuracy,
        wake=lambda: loop.call_soon_threadsafe(wake.set))
    slots.sessions.add(session)
    sender = asyncio.create_task(_sender(ws, session, wake))
    try:
        await ws.send_text(S.Hello(frame_rate=settings.frame_rate,
                                   scenes=preset_catalog(),
                                   accuracy=list(PRESETS),
                                   sweepable=list(SWEEPABLE)).model_dump_json())
        session.start()
        while True:
            msg = await ws.receive()
            if msg["type"] == "websocket.disconnect":
                break
            text = msg.get("text")
            if text is None:
                await _put(session, S.Error(message="binary messages are not accepted; "
                                                    "send JSON text tagged by 'type'"))
                continue
            try:
                parsed = S.CLIENT_MESSAGE.validate_json(text)
            except ValidationError as exc:
                message, detail = S.describe_error(exc)
                try:
                    kind = json.loads(text).get("type")
                except (ValueError, AttributeError):
                    kind = None
                if kind is not None and kind not in S.CLIENT_TYPES:
                    message = (f"unknown message type {kind!r}; expected one of "
                               f"{', '.join(S.CLIENT_TYPES)}")
                await _put(session, S.Error(message=message, detail=detail))
                continue
            session.submit(parsed)
    except WebSocketDisconnect:
        pass
    finally:
        slots.release()
        slots.sessions.discard(session)
        session.close()
        sender.cancel()
        try:
            await sender
        except (asyncio.CancelledError, WebSocketDisconnect, RuntimeError, OSError):
            pass
        except Exception:  # a broken socket while sending: the client has gone
            log.debug("sender ended", exc_info=True)
