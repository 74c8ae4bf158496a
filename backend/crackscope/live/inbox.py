"""The bounded queue of control messages from the event loop to a session's thread.

A ``set_eps0`` replaces one still waiting (only the latest strain matters); every other
message takes a place, and ``put`` says False once ``limit`` are waiting, so the web
layer can close a client that sends faster than its session works.  ``close`` drops
whatever waits: a ``start`` queued by a client that has gone never runs.
"""

from __future__ import annotations

import threading
from collections import deque


class Inbox:
    def __init__(self, limit: int):
        self.limit = limit
        self._q: deque = deque()
        self._cv = threading.Condition()
        self.closed = False
        self.coalesced = 0

    def put(self, msg) -> bool:
        """Queue ``msg``; False (and nothing queued) when the queue is full."""
        with self._cv:
            if self.closed:
                return True
            if getattr(msg, "type", None) == "set_eps0":
                for i, old in enumerate(self._q):
                    if getattr(old, "type", None) == "set_eps0":
                        self._q[i] = msg
                        self.coalesced += 1
                        return True
            if len(self._q) >= self.limit:
                return False
            self._q.append(msg)
            self._cv.notify()
            return True

    def get(self, timeout: float | None = None):
        """The next message, or None when closed or nothing came within ``timeout``."""
        with self._cv:
            if not self._q and not self.closed and timeout:
                self._cv.wait(timeout)
            if self.closed or not self._q:
                return None
            return self._q.popleft()

    def __len__(self) -> int:
        with self._cv:
            return len(self._q)

    def close(self) -> None:
        with self._cv:
            self.closed = True
            self._q.clear()
            self._cv.notify_all()
