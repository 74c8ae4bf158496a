"""WebSocket /ws/live: one client, one live simulation (protocol in ``schemas``).

A presenter may share its session (``{"type": "share"}``: answered with a short code);
``/ws/live?watch=CODE`` then receives the same frames and events without a simulation of
its own, and may not drive it (``watch.py``).  When the presenter leaves, every viewer
is told.

Here: admission (the Origin check, watch mode, the session, its seat for a slot and its
share) and the connection's life.  Its tasks, the sender (``livesocket.send_outbox``)
and the receive loop (``liverouter``), belong to one group (``livesocket.first_ends``):
when either ends, for whatever reason, the other is cancelled, so none outlives the
socket.  Live slots, places in line and shares count by the client's address.
"""

from __future__ import annotations

import asyncio
import logging
import time

from fastapi import APIRouter, WebSocket

from ...live import LiveSession
from .. import schemas as S
from ..client import address_key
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
        await ws.accept()
        await LiveConnection(ws, settings).serve()


class LiveConnection:
    """One presenter connection: its session (no thread until its first ``start``), its
    seat for a live slot, its share (published when it asks) and what its tasks share."""

    def __init__(self, ws: WebSocket, settings) -> None:
        self.ws, self.settings = ws, settings
        self.slots: LiveSlots = ws.app.state.live
        self.hub: ShareHub = ws.app.state.shares
        self.line: WaitingLine = ws.app.state.waiting
        self.client = address_key(ws)
        self.opened = time.monotonic()
        self.wake = asyncio.Event()  # the session has output
        self.room = asyncio.Event()  # the outbox has had messages taken
        self.flow = FrameFlow()
        loop = asyncio.get_running_loop()
        self.session = LiveSession(
            frame_rate=settings.frame_rate, queue_limit=settings.live_queue,
            default_accuracy=settings.live_accuracy,
            wake=lambda: call_soon(loop, self.wake.set),
            control_limit=settings.live_controls, idle_s=settings.live_idle_s,
            max_s=settings.live_max_s, memory_budget=settings.run_memory_budget(),
            nice=settings.live_nice, hold_s=settings.live_hold_s,
            pick_threads=settings.pick_threads, max_beads=settings.max_beads,
            on_exit=lambda: self._free_when_ended(loop))
        self.seat = Seat(self.client, begin=self.begin, tell=self._tell_place)
        self.share = self.hub.new(self.session.want_sizes)

    def _tell_place(self, place: int, waiting: int) -> None:
        self.session.outbox.put_latest(  # never blocks
            "busy", place_message(self.slots, len(self.hub.shares), place,
                                  waiting).model_dump_json())

    async def serve(self) -> None:
        self.slots.sessions.add(self.session)
        try:
            await first_ends(
                send_outbox(self.ws, self.session, self.wake, self.share, self.flow, self.room),
                receive_loop(self))
        finally:
            self.line.leave(self.seat)
            self.hub.end(self.share, S.Ended(message=(
                "the presenter left: this shared session has ended")).model_dump_json())
            self.slots.sessions.discard(self.session)
            self.session.close()

    def begin(self) -> None:
        """Start the session's thread on the slot just taken for it."""
        try:
            self.session.start()
        except RuntimeError:  # no thread could start: the slot is not held
            self.slots.release(self.client)
            raise

    def _free_when_ended(self, loop) -> None:
        """Called by the session's thread in its last lines: once it has ended, its slot is
        given back and handed to the first in line (so threads never outnumber slots)."""
        session, slots, line, client = self.session, self.slots, self.line, self.client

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
