"""Shared live sessions: a presenter's run watched by many viewers.

The presenter's socket sender hands every message it sends to its ``Share``, which fans
it out: the same frame bytes (encoded once) go to every viewer, and text messages are
passed on unchanged.  Each viewer has its own bounded queue and a one-slot frame buffer
(a slow viewer skips frames; one that stops reading text messages is dropped), drained by
its own task, so no viewer can slow the presenter or another viewer.  A late joiner gets
the last ``started``, ``stats`` and ``profile`` messages and the run's recent points.

A share is named by a short code (letters and digits that cannot be confused).
Watching holds no live slot: the cap counts simulations, not viewers.
"""

from __future__ import annotations

import asyncio
import json
import logging
import secrets
from collections import deque

log = logging.getLogger("crackscope.share")

CODE_ALPHABET = "ABCDEFGHJKMNPQRSTUVWXYZ23456789"
CODE_LENGTH = 6
REPLAYED = ("started", "stats", "profile")  # the latest of each goes to a late joiner
POINTS_KEPT = 200


def _kind(text: str) -> str | None:
    """The message's ``type`` (messages are JSON objects tagged by it)."""
    head = text[:40]
    if head.startswith('{"type":"'):
        return head[9:head.find('"', 9)]
    try:
        return json.loads(text).get("type")
    except (ValueError, AttributeError):
        return None


IN_FLIGHT = 2  # frames sent but not yet acknowledged, for a viewer that acknowledges


class Viewer:
    """One watching socket: a bounded text queue and the latest frame.

    A viewer that acknowledges frames (``{"type": "seen"}`` after each) has at most
    ``IN_FLIGHT`` frames on their way, so a slow screen gets fresh frames instead of
    a backlog in the socket buffers; one that never acknowledges is sent every frame
    the socket takes."""

    def __init__(self, send_text, send_bytes, *, limit: int):
        self._send_text, self._send_bytes = send_text, send_bytes
        self._texts: deque[str] = deque()
        self._frame: bytes | None = None
        self._wake = asyncio.Event()
        self.limit = limit
        self.overflowed = False
        self.closed = False
        self.frames_sent = 0
        self.frames_skipped = 0
        self.acks = False
        self.in_flight = 0

    def ack(self) -> None:
        self.acks = True
        self.in_flight = max(0, self.in_flight - 1)
        self._wake.set()

    def push_text(self, text: str) -> None:
        if len(self._texts) >= self.limit:
            self.overflowed = True  # it stopped reading: dropped by its task
        else:
            self._texts.append(text)
        self._wake.set()

    def push_frame(self, data: bytes) -> None:
        if self._frame is not None:
            self.frames_skipped += 1
        self._frame = data
        self._wake.set()

    def close(self) -> None:
        self.closed = True
        self._wake.set()

    async def run(self) -> None:
        """Send what arrives until closed (its last texts sent) or overflowed."""
        while True:
            await self._wake.wait()
            self._wake.clear()
            if self.overflowed:
                return
            while self._texts:
                await self._send_text(self._texts.popleft())
            if self.closed:
                return
            if self._frame is not None and not (self.acks and self.in_flight >= IN_FLIGHT):
                data, self._frame = self._frame, None
                self.in_flight += 1
                await self._send_bytes(data)
                self.frames_sent += 1


class Share:
    """A presenter's session and its viewers.  Every presenter's sender relays through
    one (so that a share published later has the latest messages for its first viewer);
    ``code`` is None until the hub publishes it."""

    def __init__(self, *, max_viewers: int):
        self.code: str | None = None
        self.max_viewers = max_viewers
        self.viewers: set[Viewer] = set()
        self.latest: dict[str, str] = {}
        self.points: deque[str] = deque(maxlen=POINTS_KEPT)
        self.last_frame: bytes | None = None
        self.ended = False

    def relay_text(self, text: str) -> None:
        kind = _kind(text)
        if kind in REPLAYED:
            self.latest[kind] = text
            if kind == "started":
                self.points.clear()
                self.latest.pop("profile", None)
        elif kind == "point":
            self.points.append(text)
        for v in self.viewers:
            v.push_text(text)

    def relay_frame(self, data: bytes) -> None:
        self.last_frame = data
        for v in self.viewers:
            v.push_frame(data)

    def add(self, viewer: Viewer) -> bool:
        if self.ended or len(self.viewers) >= self.max_viewers:
            return False
        for kind in REPLAYED:
            if kind in self.latest:
                viewer.push_text(self.latest[kind])
        for p in self.points:
            viewer.push_text(p)
        if self.last_frame is not None:
            viewer.push_frame(self.last_frame)
        self.viewers.add(viewer)
        return True

    def discard(self, viewer: Viewer) -> None:
        self.viewers.discard(viewer)

    def end(self, text: str) -> None:
        """Say ``text`` to every viewer, then close them."""
        self.ended = True
        for v in list(self.viewers):
            v.push_text(text)
            v.close()


class ShareHub:
    """The shares of one server, by code (bounded)."""

    def __init__(self, *, max_shares: int, max_viewers: int):
        self.max_shares = max_shares
        self.max_viewers = max_viewers
        self.shares: dict[str, Share] = {}

    def new(self) -> Share:
        return Share(max_viewers=self.max_viewers)

    def publish(self, share: Share) -> bool:
        """Give the share a code (once); False when the server has its maximum of shares."""
        if share.code is not None:
            return True
        if len(self.shares) >= self.max_shares:
            return False
        while True:
            code = "".join(secrets.choice(CODE_ALPHABET) for _ in range(CODE_LENGTH))
            if code not in self.shares:
                break
        share.code = code
        self.shares[code] = share
        return True

    def get(self, code: str) -> Share | None:
        return self.shares.get(code.strip().upper())

    def end(self, share: Share, text: str) -> None:
        share.end(text)
        if share.code is not None:
            self.shares.pop(share.code, None)

    @property
    def viewers(self) -> int:
        return sum(len(s.viewers) for s in self.shares.values())
