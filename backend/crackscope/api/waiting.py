"""Clients waiting for a live slot: first come, first served, bounded.

A client over the cap stays connected and in line: it is told its place whenever it
changes and takes the slot that frees when it is first (a newcomer joins the line while
anyone waits, so nobody is passed over).  Only when the line is full is it told busy
and closed, to ask again later.
"""

from __future__ import annotations

import asyncio
from collections import deque

from fastapi import WebSocket, WebSocketDisconnect

from . import schemas as S


class WaitingLine:
    def __init__(self, limit: int):
        self.limit = limit
        self._line: deque[object] = deque()

    def join(self) -> object | None:
        """A ticket at the end of the line; None when the line is full."""
        if len(self._line) >= self.limit:
            return None
        ticket = object()
        self._line.append(ticket)
        return ticket

    def position(self, ticket: object) -> int:
        """1 for the first in line."""
        return self._line.index(ticket) + 1

    def leave(self, ticket: object) -> None:
        try:
            self._line.remove(ticket)
        except ValueError:
            pass

    def __len__(self) -> int:
        return len(self._line)


WAIT_POLL = 0.25  # s between looks for a free slot while in line


def _busy(slots, hub, message: str, **place) -> str:
    return S.Busy(message=message, max_live=slots.max_live, shared=len(hub.shares),
                  **place).model_dump_json()


async def refuse(ws: WebSocket, slots, refused: str) -> None:
    message = (f"all {slots.max_live} live simulations are in use and the line is full; "
               "try again when one is free" if refused == "busy" else
               f"this client has {slots.per_client} live sessions already "
               "(CRACKSCOPE_MAX_LIVE_PER_CLIENT)")
    await ws.send_text(_busy(slots, ws.app.state.shares, message))
    await ws.close(code=1013, reason="busy")


async def wait_in_line(ws: WebSocket, slots, line, client: str) -> str | None:
    """Keep a client over the cap in line, told its place, until it is first and a slot
    frees (None: it has one), it leaves (``"gone"``) or the line is full (``"busy"``)."""
    ticket = line.join()
    if ticket is None:
        return "busy"
    receive = asyncio.ensure_future(ws.receive())
    told = None
    try:
        while True:
            place = line.position(ticket)
            if place == 1:
                refused = slots.acquire(client)
                if refused != "busy":
                    return refused
            if (place, len(line)) != told:
                told = (place, len(line))
                await ws.send_text(_busy(slots, ws.app.state.shares, (
                    f"all {slots.max_live} live simulations are in use; number {place} of "
                    f"{len(line)} in line for the next free one"), position=place,
                    waiting=len(line)))
            done, _ = await asyncio.wait({receive}, timeout=WAIT_POLL)
            if receive in done:  # what a client in line says is not acted on
                if receive.result()["type"] == "websocket.disconnect":
                    return "gone"
                receive = asyncio.ensure_future(ws.receive())
    except (WebSocketDisconnect, RuntimeError, OSError):
        return "gone"
    finally:
        line.leave(ticket)
        if not receive.done():
            receive.cancel()
