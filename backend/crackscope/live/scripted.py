"""A live session run by a script instead of a client, in the caller's thread, at set
simulated times: the controls a client would send, applied between chunks exactly as
the session's own thread applies them.  Its clock gives every chunk the session's
target time, so the chunks (and with them the step controller's looks) are the same
on every machine and a scripted run repeats exactly.  For tests and benchmarks."""

from __future__ import annotations

import json
from typing import Callable

from .messages import CLIENT_MESSAGE
from .session import LiveSession

STATS_EVERY = 10  # chunks between stats (and speed fits)


class ChunkClock:
    """A clock that moves by TICK at every reading: a binary fraction just under the
    session's CHUNK_TARGET, so differences are exact and a chunk (its size times
    CHUNK_TARGET / TICK, rounded down) stays the size it is."""

    TICK = 2.0 ** -7

    def __init__(self):
        self.now = 0.0

    def __call__(self) -> float:
        self.now += self.TICK
        return self.now


class ScriptedSession:
    """A ``LiveSession`` on a ``ChunkClock``; ``messages`` holds what it sent."""

    def __init__(self):
        self.session = LiveSession(clock=ChunkClock())
        self.messages: list[dict] = []

    def control(self, **msg) -> None:
        self.session.handler.handle(CLIENT_MESSAGE.validate_python(msg))

    def run_until(self, done: Callable[[], bool]) -> None:
        """Run chunks until ``done()`` or until the run is no longer running."""
        s, chunks = self.session, 0
        while not done() and s.state == "running":
            s.run.work(s.wait_for_control)
            chunks += 1
            if chunks % STATS_EVERY == 0:
                s.out.stats(s.run, s.clock())
            self.messages.extend(json.loads(text) for what, text in s.outbox.take()
                                 if what == "text")

    def of_type(self, kind: str) -> list[dict]:
        return [m for m in self.messages if m["type"] == kind]
