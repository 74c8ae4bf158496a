"""The cap on simultaneous live sessions, in all and per client, and the open sessions.
A slot is taken when a session's simulation thread starts (its connection's first
``start``, or its turn in the waiting line) and given back once that thread has ended (not
when the socket closes), so the cap counts simulation threads.  A connection that never
sends ``start`` holds no slot."""

from __future__ import annotations

import threading
from collections import Counter

from ..live import LiveSession


class LiveSlots:
    """At most ``max_live`` live sessions at once, ``per_client`` of them for one client;
    the last ``reserved`` of them only for a presenter's page (a teacher's own slot)."""

    def __init__(self, max_live: int, per_client: int | None = None, reserved: int = 0):
        self.max_live = max_live
        self.per_client = per_client
        self.reserved = reserved
        self._lock = threading.Lock()
        self.sessions: set[LiveSession] = set()
        self._active = 0
        self._presenters = 0  # of them taken by presenters' pages
        self._by_client: Counter = Counter()

    def _refusal(self, client: str | None, presenter: bool) -> str | None:
        if self._active >= self.max_live:
            return "busy"
        if not presenter and self._active - self._presenters >= self.max_live - self.reserved:
            return "busy"  # what is left is kept for presenters
        if (client is not None and self.per_client is not None
                and self._by_client[client] >= self.per_client):
            return "client"
        return None

    def acquire(self, client: str | None = None, presenter: bool = False) -> str | None:
        """Take a slot; None, or why not (``"busy"`` or ``"client"``)."""
        with self._lock:
            refused = self._refusal(client, presenter)
            if refused is not None:
                return refused
            self._active += 1
            self._presenters += presenter
            if client is not None:
                self._by_client[client] += 1
            return None

    def release(self, client: str | None = None, presenter: bool = False) -> None:
        with self._lock:
            self._active = max(0, self._active - 1)
            self._presenters = max(0, self._presenters - presenter)
            if client is not None and self._by_client[client] > 0:
                self._by_client[client] -= 1
                if not self._by_client[client]:
                    del self._by_client[client]

    def held(self, client: str) -> int:
        return self._by_client[client]

    @property
    def active(self) -> int:
        return self._active

    @staticmethod
    def threads() -> int:
        """Live-session threads alive in this process now (what the cap is about)."""
        return sum(t.name == "crackscope-live" for t in threading.enumerate())
