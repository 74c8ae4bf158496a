"""Shared live sessions: a presenter's run watched by many viewers.

The presenter's socket sender hands every message it sends to its ``Share``, which fans
it out: the same frame bytes go to every viewer of one canvas size bucket (the session
encodes each instant once per bucket its viewers asked for), and text messages are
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
PRIVATE = ("shared", "unshared")  # the presenter's own (its token): never relayed


def _kind(text: str) -> str | None:
    """The message's ``type`` (messages are JSON objects tagged by it)."""
    head = text[:40]
    if head.startswith('{"type":"'):
        return head[9:head.find('"', 9)]
    try:
        return json.loads(text).get("type")
    except (ValueError, AttributeError):
        return None


IN_FLIGHT = 2  # frames sent but not yet acknowledged, for a client that acknowledges


class FrameFlow:
    """At most ``IN_FLIGHT`` frames on their way to a client that acknowledges them
    (``{"type": "seen"}`` once it has drawn or dropped each), so that a slow screen gets
    fresh frames instead of a backlog in the socket buffers; a client that never
    acknowledges is sent every frame its socket takes."""

    def __init__(self) -> None:
        self.acks = False
        self.in_flight = 0

    def ack(self) -> None:
        self.acks = True
        self.in_flight = max(0, self.in_flight - 1)

    def may_send(self) -> bool:
        return not (self.acks and self.in_flight >= IN_FLIGHT)

    def sent(self) -> None:
        self.in_flight += 1


class Viewer:
    """One watching socket: a bounded text queue, the latest frame (of its size bucket:
    ``size``, None until it says its canvas) and a ``FrameFlow``."""

    def __init__(self, send_text, send_bytes, *, limit: int):
        self._send_text, self._send_bytes = send_text, send_bytes
        self._texts: deque[str] = deque()
        self._frame: bytes | None = None
        self._wake = asyncio.Event()
        self.limit = limit
        self.size: tuple[int, int] | None = None
        self.address: str | None = None
        self.flow = FrameFlow()
        self.overflowed = False
        self.closed = False
        self.frames_sent = 0
        self.frames_skipped = 0

    def ack(self) -> None:
        self.flow.ack()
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
            if self._frame is not None and self.flow.may_send():
                data, self._frame = self._frame, None
                self.flow.sent()
                await self._send_bytes(data)
                self.frames_sent += 1


class Share:
    """A presenter's session and its viewers.  Every presenter's sender relays through
    one (so that a share published later has the latest messages for its first viewer);
    ``code`` is None until the hub publishes it."""

    def __init__(self, *, max_viewers: int, on_sizes=lambda sizes: None,
                 per_address: int | None = None, max_sizes: int = 4):
        self.code: str | None = None
        self.owner: str | None = None  # who published it (the presenter's address)
        self.max_viewers = max_viewers
        self.per_address = per_address or max_viewers  # viewers from one address
        self.max_sizes = max_sizes
        self.viewers: set[Viewer] = set()
        self.latest: dict[str, str] = {}
        self.points: deque[str] = deque(maxlen=POINTS_KEPT)
        self.last_frame: bytes | None = None
        self.last_sized: dict[tuple[int, int], bytes] = {}
        self.ended = False
        self._on_sizes = on_sizes  # tells the session which sizes to encode for

    def sizes(self) -> set[tuple[int, int]]:
        return {v.size for v in self.viewers if v.size is not None}

    def set_size(self, viewer: Viewer, size: tuple[int, int]) -> None:
        """A viewer's canvas size bucket: from the next frame on it gets frames of it; a
        new bucket beyond ``max_sizes`` is snapped to the nearest one encoded already."""
        others = {v.size for v in self.viewers if v is not viewer and v.size is not None}
        if size not in others and len(others) >= self.max_sizes:
            size = min(others, key=lambda s: abs(s[0] - size[0]) + abs(s[1] - size[1]))
        if viewer.size != size:
            viewer.size = size
            self._on_sizes(self.sizes())

    def relay_text(self, text: str) -> None:
        kind = _kind(text)
        if kind in PRIVATE:
            return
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
        """The presenter's frame: for viewers of no size, or of a size not encoded yet."""
        self.last_frame = data
        for v in self.viewers:
            if v.size not in self.last_sized:
                v.push_frame(data)

    def relay_sized(self, sized: dict[tuple[int, int], bytes]) -> None:
        """The same instant encoded once per size bucket viewers asked for."""
        self.last_sized = sized
        for v in self.viewers:
            if v.size in sized:
                v.push_frame(sized[v.size])

    def add(self, viewer: Viewer, address: str | None = None) -> bool:
        viewer.address = address
        if (self.ended or len(self.viewers) >= self.max_viewers or address is not None
                and sum(v.address == address for v in self.viewers) >= self.per_address):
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
        if viewer.size is not None:
            self._on_sizes(self.sizes())

    def end(self, text: str) -> None:
        """Say ``text`` to every viewer, then close them."""
        self.ended = True
        for v in list(self.viewers):
            v.push_text(text)
            v.close()

    def reopen(self) -> None:
        """After an end: no code and no viewers, ready to be published again."""
        self.code, self.ended = None, False
        self.viewers = set()
        self._on_sizes(set())


class ShareHub:
    """The shares of one server, by code (bounded)."""

    def __init__(self, *, max_shares: int, max_viewers: int, per_address: int | None = None,
                 viewers_per_address: int | None = None, max_sizes: int = 4):
        self.max_shares = max_shares
        self.max_viewers = max_viewers
        self.per_address = per_address or max_shares  # shares of one presenter address
        self.viewers_per_address = viewers_per_address
        self.max_sizes = max_sizes
        self.shares: dict[str, Share] = {}

    def new(self, on_sizes=lambda sizes: None) -> Share:
        return Share(max_viewers=self.max_viewers, on_sizes=on_sizes,
                     per_address=self.viewers_per_address, max_sizes=self.max_sizes)

    def publish(self, share: Share, owner: str | None = None) -> str | None:
        """Give the share a code (once); None, or why not (the server's or the owner's
        maximum of shares)."""
        if share.code is not None:
            return None
        if len(self.shares) >= self.max_shares:
            return f"all {self.max_shares} shared sessions of this server are in use"
        if owner is not None and sum(s.owner == owner
                                     for s in self.shares.values()) >= self.per_address:
            return (f"this address shares {self.per_address} sessions already "
                    "(CRACKSCOPE_MAX_SHARES_PER_ADDRESS)")
        while True:
            code = "".join(secrets.choice(CODE_ALPHABET) for _ in range(CODE_LENGTH))
            if code not in self.shares:
                break
        share.code, share.owner = code, owner
        self.shares[code] = share
        return None

    def get(self, code: str) -> Share | None:
        return self.shares.get(code.strip().upper())

    def end(self, share: Share, text: str) -> None:
        share.end(text)
        if share.code is not None:
            self.shares.pop(share.code, None)

    @property
    def viewers(self) -> int:
        return sum(len(s.viewers) for s in self.shares.values())
