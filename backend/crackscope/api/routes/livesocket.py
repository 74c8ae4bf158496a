"""What moves between a live session and its WebSocket: the sender task (outbox to
socket and to the viewers of its share), must-arrive messages put from the event loop,
the close after the last words, the hello, and the checks on what arrives (origin, JSON depth,
message type)."""

from __future__ import annotations

import asyncio
import json

from fastapi import WebSocket

from ...accuracy import PRESETS
from ...live import LiveSession
from ...scene import preset_catalog
from ...sweeps.spec import SWEEPABLE
from .. import schemas as S
from ..share import FrameFlow, Share
from .jobs import kernels_loaded

#: Nesting of a control message's JSON beyond which it is refused (and the socket closed).
MAX_JSON_DEPTH = 32
POLICY_VIOLATION = 1008


async def send_outbox(ws: WebSocket, session: LiveSession, wake: asyncio.Event,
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


async def close_after_outbox(ws: WebSocket, session: LiveSession, reason: str,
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


async def put(session: LiveSession, msg) -> None:
    """Queue a must-arrive message from the event loop without blocking it."""
    while not session.outbox.has_room() and not session.outbox.closed:
        await asyncio.sleep(0.01)
    session.outbox.put_must(msg.model_dump_json(), block=False)


def hello(settings, watching: str | None = None, resumed: str | None = None) -> str:
    return S.Hello(frame_rate=settings.frame_rate, scenes=preset_catalog(),
                   accuracy=list(PRESETS), sweepable=list(SWEEPABLE), watching=watching,
                   resumed=resumed, kernels_ready=kernels_loaded()).model_dump_json()


def message_type(text: str) -> str | None:
    try:
        kind = json.loads(text).get("type")
    except (ValueError, AttributeError, RecursionError):
        return None
    return kind if isinstance(kind, str) else None


def call_soon(loop: asyncio.AbstractEventLoop, fn) -> None:
    """``fn`` on the event loop, from any thread; nothing once the loop has closed (a
    session's last lines may run after the server stopped)."""
    try:
        loop.call_soon_threadsafe(fn)
    except RuntimeError:
        pass
