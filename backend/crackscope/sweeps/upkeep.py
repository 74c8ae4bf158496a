"""What keeps the job runner sound: the lease of its store (one runner per database runs
the jobs) and a log of its errors that says each kind once, not once a loop."""

from __future__ import annotations

import hashlib
import logging
import math
import os
import socket
import time
import uuid

from .store import Store

log = logging.getLogger("crackscope.jobs")


class ErrorLog:
    """The runner's errors in the log: the first with its traceback, a repeat of the same
    kind of error once every ``every_s`` seconds, in one line."""

    def __init__(self, every_s: float):
        self.every_s, self.last, self.said_at, self.repeats = every_s, None, -math.inf, 0

    def report(self, exc: Exception, where) -> None:
        kind = f"{type(exc).__name__}: {exc}"
        now = time.monotonic()
        if kind != self.last:
            self.last, self.said_at, self.repeats = kind, now, 0
            log.error("job runner error on %s", where, exc_info=exc)
        elif now - self.said_at >= self.every_s:
            log.error("job runner error on %s, %d times more: %s", where, self.repeats, kind)
            self.said_at, self.repeats = now, 0
        else:
            self.repeats += 1

    def clear(self) -> None:
        if self.last is not None:
            log.info("job runner working again")
        self.last = None


class Lease:
    """The store's lease, held by the one runner that dispatches points; a runner that
    does not hold it stands by, read-only (its server refuses submissions and cancels,
    ``JobService.read_only_reason``), and takes over once the holder stops renewing it."""

    def __init__(self, store: Store, ttl_s: float):
        self.store, self.ttl_s = store, ttl_s
        self.owner = f"{socket.gethostname()}:{os.getpid()}:{uuid.uuid4().hex[:8]}"
        self.holder: str | None = None
        self._renewed = -math.inf

    @property
    def holder_id(self) -> str | None:
        """The holder as the public may see it: a stable hash, never its host or pid."""
        if self.holder is None:
            return None
        return "server-" + hashlib.sha256(self.holder.encode()).hexdigest()[:10]

    @property
    def held(self) -> bool:
        return self.holder == self.owner

    @property
    def same_process(self) -> bool:
        """The holder is another runner of this very process (an app started twice on one
        store, as test harnesses do): one server, not two."""
        return (self.holder is not None
                and self.holder.rsplit(":", 1)[0] == self.owner.rsplit(":", 1)[0])

    def renew(self, force: bool = False) -> bool:
        """Take or renew the lease (at most every ttl/3 s); True while this runner holds it."""
        now = time.monotonic()
        if force or now - self._renewed >= self.ttl_s / 3:
            self._renewed = now
            was = self.holder
            self.holder = self._hold()
            if self.holder != was:
                if self.held:
                    log.info("this server runs the jobs of %s", self.store.path)
                else:
                    log.warning("the jobs of %s are run by another server (%s, %s); this "
                                "one stands by", self.store.path, self.holder_id, self.holder)
        return self.held

    def _hold(self) -> str:
        """Take or renew the store's lease row for ``ttl_s`` seconds; its holder now."""
        now = time.time()
        with self.store.tx() as db:
            row = db.execute("SELECT owner, expires FROM lease WHERE id=1").fetchone()
            if row is not None and row["owner"] != self.owner and row["expires"] > now:
                return row["owner"]
            db.execute("INSERT INTO lease (id, owner, expires) VALUES (1, ?, ?) "
                       "ON CONFLICT(id) DO UPDATE SET owner=excluded.owner, "
                       "expires=excluded.expires", (self.owner, now + self.ttl_s))
            return self.owner

    def release(self) -> None:
        if self.held:
            with self.store.tx() as db:
                db.execute("DELETE FROM lease WHERE id=1 AND owner=?", (self.owner,))
            self.holder = None
