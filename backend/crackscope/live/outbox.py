"""The outbox between a session's simulation thread and the event loop.

* must-arrive messages (breaks, points, stop reasons, errors, acks) in a
  bounded FIFO: when it is full the simulation thread waits, so a client that
  stops reading pauses its own run instead of growing the server's memory;
* replaceable messages (the latest stats and tip profile) in one slot per kind;
* the latest binary frame in one slot: a newer frame replaces an unsent one;
  beside it, the same instant encoded for the sizes viewers of a shared session
  asked for (one slot per size bucket, replaced together with the frame);
* ``frame_wanted``: whether the reader can send a frame now (its client has drawn
  the frames on their way); a session makes its clock's frames only while it is
  set, so no frame is encoded only to be replaced unsent, and may hold its
  simulation until it is (``wait_wanted``).
"""

from __future__ import annotations

import threading
from collections import deque
from typing import Callable


class Outbox:
    """Bounded must-arrive FIFO plus replace-latest slots; see the module doc."""

    def __init__(self, limit: int, wake: Callable[[], None]):
        self._cv = threading.Condition()
        self._must: deque[str] = deque()
        self._latest: dict[str, str] = {}
        self._frame: bytes | None = None
        self._sized: dict[tuple[int, int], bytes] = {}
        self._wake = wake
        self._wake_pending = False
        self.limit = limit
        self.closed = False
        self.frames_replaced = 0
        self.frames_put = 0
        self.max_must = 0
        self._wanted = threading.Event()  # frame_wanted, set by the reader
        self._wanted.set()

    @property
    def frame_wanted(self) -> bool:
        return self._wanted.is_set()

    @frame_wanted.setter
    def frame_wanted(self, wanted: bool) -> None:
        if wanted != self._wanted.is_set():
            (self._wanted.set if wanted else self._wanted.clear)()

    def wait_wanted(self, timeout: float) -> bool:
        """Wait until the reader wants a frame (at most ``timeout`` s); whether it does."""
        return self._wanted.wait(timeout)

    def _poke(self) -> None:
        if not self._wake_pending:
            self._wake_pending = True
            self._wake()

    def put_must(self, text: str, *, block: bool = True) -> bool:
        """Queue a message that must arrive; waits while the queue is full."""
        with self._cv:
            while block and len(self._must) >= self.limit and not self.closed:
                self._cv.wait(0.25)
            if self.closed:
                return False
            self._must.append(text)
            self.max_must = max(self.max_must, len(self._must))
            self._poke()
            return True

    def has_room(self) -> bool:
        with self._cv:
            return len(self._must) < self.limit

    def put_latest(self, key: str, text: str) -> None:
        with self._cv:
            self._latest[key] = text
            self._poke()

    def put_frame(self, data: bytes, sized: dict[tuple[int, int], bytes] | None = None) -> None:
        """The latest frame, and the same instant for other size buckets (``sized``)."""
        with self._cv:
            if self._frame is not None:
                self.frames_replaced += 1
            self._frame = data
            self._sized = sized or {}
            self.frames_put += 1
            self._poke()

    def forget_latest(self) -> None:
        """Drop the unsent replaceable messages and frame (a new run makes them stale)."""
        with self._cv:
            self._latest.clear()
            self._frame = None
            self._sized = {}

    def take(self) -> list[tuple[str, str | bytes | dict]]:
        """Everything waiting: must-arrive first (in order), then latest, then the frame
        (``bytes``), then the frames for other sizes (``sized``: bucket -> bytes)."""
        with self._cv:
            out: list[tuple[str, str | bytes]] = [("text", t) for t in self._must]
            self._must.clear()
            out += [("text", t) for t in self._latest.values()]
            self._latest.clear()
            if self._frame is not None:
                out.append(("bytes", self._frame))
                self._frame = None
            if self._sized:
                out.append(("sized", self._sized))
                self._sized = {}
            self._wake_pending = False
            self._cv.notify_all()
            return out

    def pending(self) -> tuple[int, int, int]:
        """(must-arrive messages, latest slots, frame bytes) waiting now."""
        with self._cv:
            return len(self._must), len(self._latest), len(self._frame or b"")

    def close(self) -> None:
        with self._cv:
            self.closed = True
            self._cv.notify_all()
