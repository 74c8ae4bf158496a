"""/ws/live?watch=CODE: a viewer of a shared session gets its presenter's frames and
events, without a slot or a simulation of its own, and may not drive it."""

from __future__ import annotations

import asyncio
import logging

from fastapi import WebSocket, WebSocketDisconnect
from pydantic import ValidationError

from ...observers.frames import size_bucket
from .. import schemas as S
from ..share import ShareHub, Viewer
from .livesocket import hello, message_type

log = logging.getLogger("crackscope.live")


async def watch(ws: WebSocket, settings, code: str) -> None:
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
    await ws.send_text(hello(settings, watching=share.code))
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
            kind = message_type(text)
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
        ended = viewer.closed and not viewer.overflowed  # closed by its share's end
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
        if viewer.overflowed or ended:
            try:
                await ws.close(code=1000 if ended else 1008)
            except (RuntimeError, OSError):
                pass
