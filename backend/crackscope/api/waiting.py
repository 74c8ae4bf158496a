"""Clients waiting for a live slot: first come, first served, bounded.

A connection asks for a slot with its first ``start``.  Over the cap it stays connected
and in line: it is told its place whenever it changes, and the line hands each slot that
frees to the first in line (a newcomer joins the line while anyone waits, so nobody is
passed over), starting its simulation with the ``start`` it sent.  The line, not the
waiting connection, does the handing out, so a client in line that stops reading holds up
nobody behind it.  Only when the line is full is a client told busy and closed, to ask
again later.  A client (its address) holds at most its cap of slots and places in line
together, and a place is held ``live_wait_s`` at most (``liverouter``).  Everything here
runs on the server's event loop.
"""

from __future__ import annotations

import asyncio
import logging
import time
from collections import deque
from typing import TYPE_CHECKING, Callable

from . import schemas as S

if TYPE_CHECKING:
    from .slots import LiveSlots

log = logging.getLogger("crackscope.live")


class Seat:
    """One connection's claim on a live slot: nothing yet, a place in line, or the slot.

    ``begin`` starts the connection's simulation thread on a slot taken for it; ``tell``
    gets ``(place, waiting)`` whenever its place in line changes.  ``turned`` is done
    when it leaves the line: with None (it has the slot) or ``"client"`` (turned away:
    its client holds its cap)."""

    def __init__(self, client: str, begin: Callable[[], None],
                 tell: Callable[[int, int], None]):
        self.client = client
        self.presenter = False  # a presenter's page: it may take a reserved slot
        self._begin, self._tell = begin, tell
        self.waiting = False
        self.joined = 0.0  # when it took its place in line (monotonic)
        self._told: tuple[int, int] | None = None
        self.turned: asyncio.Future = asyncio.get_running_loop().create_future()

    def _turn(self, refused: str | None) -> None:
        self.waiting = False
        try:
            if refused is None:
                self._begin()
        finally:
            if not self.turned.done():
                self.turned.set_result(refused)

    def _place(self, place: int, waiting: int) -> None:
        if (place, waiting) != self._told:
            self._told = (place, waiting)
            self._tell(place, waiting)


class WaitingLine:
    def __init__(self, limit: int, slots: LiveSlots):
        self.limit = limit
        self.slots = slots
        self._line: deque[Seat] = deque()

    def ask(self, seat: Seat) -> str | None:
        """At a connection's first ``start``: None (the slot is taken: start its thread),
        ``"line"`` (in line now; the line starts it when its turn comes), or why not:
        ``"busy"`` (the line is full) or ``"client"`` (its client's cap)."""
        if not self._line or seat.presenter:  # a presenter passes the line to its own slot
            refused = self.slots.acquire(seat.client, seat.presenter)
            if refused != "busy":
                return refused
        if len(self._line) >= self.limit:
            return "busy"
        cap = self.slots.per_client
        if cap is not None and self.slots.held(seat.client) + self.places(seat.client) >= cap:
            return "client"  # its slots and places in line together
        seat.waiting = True
        seat.joined = time.monotonic()
        self._line.append(seat)
        self.hand_out()
        return "line"

    def hand_out(self) -> None:
        """Free slots to the first in line, in order; then tell everyone their place."""
        while self._line:
            refused = self.slots.acquire(self._line[0].client, self._line[0].presenter)
            if refused == "busy":
                break
            seat = self._line.popleft()
            try:
                seat._turn(refused)
            except Exception:  # its thread could not start: it gave the slot back
                log.exception("a live session from the line did not start")
        for place, seat in enumerate(self._line, 1):
            seat._place(place, len(self._line))

    def leave(self, seat: Seat) -> None:
        if seat.waiting:
            seat.waiting = False
            self._line.remove(seat)
            self.hand_out()  # the places behind it move up

    def places(self, client: str) -> int:
        return sum(seat.client == client for seat in self._line)

    def __len__(self) -> int:
        return len(self._line)


def busy(slots: LiveSlots, shared: int, message: str, **place) -> S.Busy:
    return S.Busy(message=message, max_live=slots.max_live, shared=shared, **place)


def place_message(slots: LiveSlots, shared: int, place: int, waiting: int) -> S.Busy:
    return busy(slots, shared, (
        f"all {slots.max_live} live simulations are in use; number {place} of "
        f"{waiting} in line for the next free one"), position=place, waiting=waiting)


def refusal(slots: LiveSlots, shared: int, refused: str) -> S.Busy:
    """The ``busy`` message of a client turned away (then closed with 1013)."""
    return busy(slots, shared, (
        f"all {slots.max_live} live simulations are in use and the line is full; "
        "try again when one is free" if refused == "busy" else
        "this place in line was held for CRACKSCOPE_LIVE_WAIT_S: ask again"
        if refused == "waited" else
        f"this client address has {slots.per_client} live sessions or places in line "
        "already (CRACKSCOPE_MAX_LIVE_PER_CLIENT)"))
