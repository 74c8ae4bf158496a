"""/ws/live?watch=CODE: a viewer of a shared session gets its presenter's frames and
events, without a slot or a simulation of its own, and may not drive it.

A viewer's tasks (its sender, ``Viewer.run``, and its receive loop) are one group
(``livesocket.first_ends``).  Seats count by address (``CRACKSCOPE_MAX_VIEWERS_PER_ADDRESS``),
a viewer changes its canvas size at most every ``VIEW_EVERY_S`` and is closed (1008) past
``EXTRA_PER_S`` (besides its acknowledgements), and an address that
tries unknown codes is answered slowly and then refused for a while (``Misses``)."""

from __future__ import annotations

import asyncio
import time
from collections import deque

from fastapi import WebSocket
from pydantic import ValidationError

from ...observers.frames import size_bucket
from .. import schemas as S
from ..share import Share, ShareHub, Viewer
from .livesocket import CLIENT_GONE, first_ends, hello, message_type

VIEW_EVERY_S = 0.5   # a viewer's size bucket changes at most this often (the latest wins)
MISS_DELAY_S = 0.25  # an unknown code is answered after this
MISS_WINDOW_S = 60.0
#: Messages a viewer may send besides one ``seen`` per frame it was sent: EXTRA_PER_S a
#: second on average, EXTRA_BURST at once (a page says its size, and seldom more).
EXTRA_PER_S, EXTRA_BURST = 4.0, 20
TOO_MANY = S.Error(message=(f"more than {EXTRA_PER_S:g} messages a second besides "
                            "acknowledgements: closed")).model_dump_json()


class Misses:
    """Unknown watch codes tried per address in the last minute."""

    def __init__(self, per_minute: int):
        self.per_minute = per_minute
        self._seen: dict[str, deque[float]] = {}

    def blocked(self, address: str) -> bool:
        times = self._seen.get(address)
        if times is None:
            return False
        while times and times[0] < time.monotonic() - MISS_WINDOW_S:
            times.popleft()
        if not times:
            del self._seen[address]
        return len(times) >= self.per_minute

    def add(self, address: str) -> None:
        if len(self._seen) > 10_000:  # bounded: the oldest addresses go first
            self._seen.pop(next(iter(self._seen)))
        self._seen.setdefault(address, deque()).append(time.monotonic())


def _misses(ws: WebSocket, settings) -> Misses:
    state = ws.app.state
    if getattr(state, "watch_misses", None) is None:
        state.watch_misses = Misses(settings.watch_misses_per_minute)
    return state.watch_misses


async def watch(ws: WebSocket, settings, code: str) -> None:
    """A viewer: the shared session's frames and events, no slot, no driving."""
    try:
        await _watch(ws, settings, code)
    except CLIENT_GONE:  # it left while being told something: nothing to say
        pass


async def _watch(ws: WebSocket, settings, code: str) -> None:
    hub: ShareHub = ws.app.state.shares
    address = ws.client.host if ws.client else "unknown"
    misses = _misses(ws, settings)
    await ws.accept()
    share = None if misses.blocked(address) else hub.get(code)
    viewer = Viewer(ws.send_text, ws.send_bytes, limit=settings.live_queue * 4)
    if share is None or not share.add(viewer, address):
        if share is None:
            misses.add(address)
            await asyncio.sleep(MISS_DELAY_S)
        await ws.send_text(S.Ended(message=_why_not(share, code)).model_dump_json())
        await ws.close(code=4404, reason="no such session")
        return
    try:
        await ws.send_text(hello(settings, watching=share.code))
        await first_ends(viewer.run(), _receive(ws, share, viewer))
    finally:
        ended = viewer.closed and not viewer.overflowed  # closed by its share's end
        share.discard(viewer)
        viewer.close()
    if viewer.overflowed or ended:
        await ws.close(code=1000 if ended else 1008)


def _why_not(share: Share | None, code: str) -> str:
    if share is None:
        return f"no shared session {code[:16]!r} (it may have ended)"
    return (f"shared session {share.code} has its {share.max_viewers} viewers already, or "
            f"{share.per_address} from this address (CRACKSCOPE_MAX_VIEWERS_PER_ADDRESS)")


async def _receive(ws: WebSocket, share: Share, viewer: Viewer) -> None:
    """What a viewer sends: acknowledgements, its canvas size (the latest applied at most
    every ``VIEW_EVERY_S``), pings; nothing else, and few (``EXTRA_PER_S``)."""
    refusal = S.Error(message=(f"this page watches shared session {share.code}: only its "
                               "presenter drives it")).model_dump_json()
    pending, last_view, seen = None, 0.0, 0
    allowance, since = float(EXTRA_BURST), time.monotonic()
    while True:
        due = None if pending is None else max(0.0, last_view + VIEW_EVERY_S - time.monotonic())
        try:
            msg = await asyncio.wait_for(ws.receive(), due)
        except TimeoutError:
            msg = {"type": "websocket.receive"}
        if msg["type"] == "websocket.disconnect":
            return
        text = msg.get("text") or ""
        kind = message_type(text)
        said = text or msg.get("bytes")
        if said and not (kind == "seen" and seen < viewer.frames_sent + 2):
            allowance = min(EXTRA_BURST, allowance + EXTRA_PER_S * (time.monotonic() - since))
            since = time.monotonic()
            if allowance < 1:
                viewer.push_text(TOO_MANY)
                await ws.close(code=1008, reason="too many messages")
                return
            allowance -= 1
        seen += kind == "seen"
        if kind == "view":
            pending = text  # parsed when it is due: only the latest counts
        elif kind == "seen":
            viewer.ack()
        elif said and kind != "ping":
            viewer.push_text(refusal)
        if pending is not None and time.monotonic() - last_view >= VIEW_EVERY_S:
            _set_view(share, viewer, pending)
            pending, last_view = None, time.monotonic()


def _set_view(share: Share, viewer: Viewer, text: str) -> None:
    """Its canvas: frames of its size bucket from now on."""
    try:
        vp = S.SetView.model_validate_json(text)
    except ValidationError as exc:
        viewer.push_text(S.Error(message=S.describe_error(exc)[0]).model_dump_json())
        return
    share.set_size(viewer, size_bucket(vp.width, vp.height))
