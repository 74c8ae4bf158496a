"""What moves between a live session and its WebSocket: the sender task (outbox to
socket and to the viewers of its share), must-arrive messages put from the event loop,
the close after the last words, the hello, the checks on what arrives (origin, JSON depth,
message type), and ``first_ends``, the one owner of a connection's tasks."""

from __future__ import annotations

import asyncio
import json
import logging
from contextlib import contextmanager

from fastapi import WebSocket, WebSocketDisconnect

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

log = logging.getLogger("crackscope.live")

#: What a task meets when its client has gone: a disconnect, uvicorn's ClientDisconnected
#: (an OSError), a send after the close (RuntimeError).
CLIENT_GONE = (WebSocketDisconnect, OSError, RuntimeError)


class TaskCount:
    """Tasks of live and watching connections alive in this process (``/api/health``)."""
    alive = 0


@contextmanager
def counted():
    TaskCount.alive += 1
    try:
        yield
    finally:
        TaskCount.alive -= 1


async def _owned(coro) -> None:
    with counted():
        try:
            await coro
        except CLIENT_GONE:
            log.debug("a connection task ended with its client", exc_info=True)
        except Exception:
            log.exception("a live connection's task failed")


async def first_ends(*coros) -> None:
    """Run ``coros`` as the tasks of one group until any of them ends, however it ends;
    the others are cancelled, and all have ended when this returns (or is cancelled)."""
    async with asyncio.TaskGroup() as group:
        tasks = [group.create_task(_owned(c)) for c in coros]
        await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
        for t in tasks:
            t.cancel()


async def send_outbox(ws: WebSocket, session: LiveSession, wake: asyncio.Event,
                      share: Share, flow: FrameFlow, room: asyncio.Event) -> None:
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
        taken = session.outbox.take()
        room.set()  # what waited for a place in the outbox (``put``) may go on
        for kind, payload in taken:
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
    for kind, payload in list(session.outbox.take()):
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


async def put(session: LiveSession, msg, room: asyncio.Event) -> None:
    """Queue a must-arrive message from the event loop, waiting for a place in the outbox
    (``room`` is set by the sender as it takes); the connection's task group cancels this
    wait when its socket ends."""
    while not session.outbox.has_room() and not session.outbox.closed:
        room.clear()
        await room.wait()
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
