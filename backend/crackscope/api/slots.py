"""The cap on simultaneous live simulations, and the sessions holding a slot."""

from __future__ import annotations

import threading

from ..live import LiveSession


class LiveSlots:
    """At most ``max_live`` live sessions at once (the app holds one)."""

    def __init__(self, max_live: int):
        self.max_live = max_live
        self._lock = threading.Lock()
        self.sessions: set[LiveSession] = set()
        self._active = 0

    def acquire(self) -> bool:
        with self._lock:
            if self._active >= self.max_live:
                return False
            self._active += 1
            return True

    def release(self) -> None:
        with self._lock:
            self._active = max(0, self._active - 1)

    @property
    def active(self) -> int:
        return self._active
