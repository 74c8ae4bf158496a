"""WebSocket /ws/live: one client, one live simulation (protocol in ``schemas``).

A presenter may share its session (``{"type": "share"}``: answered with a short code and a
presenter token); ``/ws/live?watch=CODE`` then receives the same frames and events without a
simulation of its own, and may not drive it (``watch.py``).  A shared session belongs to its
presenter, not to one socket (``presenters.py``): a socket bringing the token
(``/ws/live?presenter=T``) takes the same run back.

Here: admission (the Origin check, watch mode, the session or the presence it takes back,
its seat for a slot and its share) and the connection's life.  Its tasks, the sender
(``livesocket.send_outbox``), the receive loop (``liverouter``) and the wait for a later
socket taking the run over, belong to one group (``livesocket.first_ends``): when any ends,
for whatever reason, the others are cancelled, so none outlives the socket.  Live slots,
places in line and shares count by the client's address.
"""

from __future__ import annotations

import asyncio
import logging
import time

from fastapi import APIRouter, WebSocket

from ...live import LiveSession
from .. import schemas as S
from ..client import address_key
from ..presenters import Presence, Presenters
from ..settings import SettingsDep
from ..share import FrameFlow, ShareHub
from ..slots import LiveSlots
from ..waiting import Seat, WaitingLine, place_message
from .livesocket import (POLICY_VIOLATION, call_soon, counted, first_ends, origin_allowed,
                         send_outbox)
from .liverouter import receive_loop
from .watch import watch

router = APIRouter(tags=["live"])
log = logging.getLogger("crackscope.live")
LEFT = "the presenter left: this shared session has ended"


@router.websocket("/ws/live")
async def live(ws: WebSocket, settings: SettingsDep) -> None:
    with counted():
        if not origin_allowed(ws, settings.allowed_origins):
            log.warning("live connection from origin %r refused", ws.headers.get("origin"))
            await ws.close(code=POLICY_VIOLATION, reason="origin not allowed")  # 403
            return
        if "watch" in ws.query_params:
            await watch(ws, settings, ws.query_params["watch"])
            return
        presenters: Presenters = ws.app.state.presenters
        held = presenters.claim(ws.query_params.get("presenter"))  # a presenter coming back
        await ws.accept()
        await LiveConnection(ws, settings, held).serve()


class LiveConnection:
    """One presenter connection: its presence (the session, with no thread until its first
    ``start``, its seat for a live slot and its share, published when it asks; or those of
    the presence it took back) and what its tasks share."""

    def __init__(self, ws: WebSocket, settings, held: Presence | None = None) -> None:
        self.ws, self.settings = ws, settings
        self.slots: LiveSlots = ws.app.state.live
        self.hub: ShareHub = ws.app.state.shares
        self.line: WaitingLine = ws.app.state.waiting
        self.presenters: Presenters = ws.app.state.presenters
        self.client = address_key(ws)
        self.opened = time.monotonic()
        self.room = asyncio.Event()  # the outbox has had messages taken
        self.flow = FrameFlow()
        self.resumed = held is not None
        self.presence = held or self._new_presence()
        self.session, self.share = self.presence.session, self.presence.share
        self.seat, self.wake = self.presence.seat, self.presence.wake

    def _new_presence(self) -> Presence:
        settings, loop = self.settings, asyncio.get_running_loop()
        wake = asyncio.Event()  # the session has output
        session = LiveSession(
            frame_rate=settings.frame_rate, queue_limit=settings.live_queue,
            default_accuracy=settings.live_accuracy,
            wake=lambda: call_soon(loop, wake.set),
            control_limit=settings.live_controls, idle_s=settings.live_idle_s,
            max_s=settings.live_max_s, memory_budget=settings.run_memory_budget(),
            nice=settings.live_nice, hold_s=settings.live_hold_s,
            pick_threads=settings.pick_threads, max_beads=settings.max_beads,
            on_exit=lambda: self._free_when_ended(loop, session, seat))
        seat = Seat(self.client, begin=lambda: self._begin(session, seat),
                    tell=lambda place, waiting: self._tell_place(session, place, waiting))
        seat.presenter = self.ws.query_params.get("present") == "1"  # may take a kept slot
        share = self.hub.new(session.want_sizes)
        self.slots.sessions.add(session)
        slots, hub, line = self.slots, self.hub, self.line

        def finish(why: str) -> None:
            line.leave(seat)
            hub.end(share, S.Ended(message=why).model_dump_json())
            slots.sessions.discard(session)
            session.close()

        presence = Presence(session, share, wake, finish, seat=seat)
        session.kept = lambda: presence.shared  # a shared run never idles out
        return presence

    def _tell_place(self, session: LiveSession, place: int, waiting: int) -> None:
        session.outbox.put_latest(  # never blocks
            "busy", place_message(self.slots, len(self.hub.shares), place,
                                  waiting).model_dump_json())

    async def serve(self) -> None:
        self.presenters.attach(self.presence, self.ws)
        try:
            await first_ends(
                send_outbox(self.ws, self.session, self.wake, self.share, self.flow, self.room),
                receive_loop(self), self._until_taken_over(self.presence.lost))
        finally:
            # a shared run is held for its presenter's return; any other ends with its socket
            self.presenters.let_go(self.presence, self.ws, LEFT)

    async def _until_taken_over(self, lost: asyncio.Future) -> None:
        await lost  # the presenter came back on another socket: this one lets go
        await self.ws.close(code=1000, reason="the presenter reconnected elsewhere")

    def begin(self) -> None:
        self._begin(self.session, self.seat)

    def _begin(self, session: LiveSession, seat: Seat) -> None:
        """Start the session's thread on the slot just taken for it."""
        try:
            session.start()
        except RuntimeError:  # no thread could start: the slot is not held
            self.slots.release(seat.client, seat.presenter)
            raise

    def _free_when_ended(self, loop, session: LiveSession, seat: Seat) -> None:
        """Called by the session's thread in its last lines: once it has ended, its slot is
        given back and handed to the first in line (so threads never outnumber slots)."""
        slots, line = self.slots, self.line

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
