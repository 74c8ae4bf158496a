"""The points in flight of the job runner, and what it enforces on them itself rather than
trusting the worker: the point timeout and a cancel."""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

log = logging.getLogger("crackscope.jobs")

#: seconds a cancelled point may take to heed its cancel flag before its worker is killed
CANCEL_GRACE_S = 0.5
#: seconds past the point timeout that the worker's own check may take to report it
TIMEOUT_GRACE_S = 2.0
#: seconds a worker may take to begin stepping a point (start, load its kernels) before
#: the timeout counts
START_GRACE_S = 60.0


@dataclass
class Flight:
    """A point in flight: its task, whose point it is, and what was asked of it."""

    task: object
    job_id: str
    idx: int
    key: str
    started: float
    cancel_at: float | None = None
    killed: bool = False

    def stop(self) -> None:
        """Ask the point to stop (cooperatively); the runner kills it if it does not."""
        if self.cancel_at is None:
            self.cancel_at = time.monotonic()
        self.task.cancel()


def enforce(flights: list[Flight], limit: float | None) -> None:
    """Kill the worker of a point past its timeout ``limit``, or cancelled and not
    stopping (a hung or stopped worker): its slot frees at once."""
    now = time.monotonic()
    for f in flights:
        if f.killed or f.task.future.done():
            continue
        began = f.task.began() or f.started + START_GRACE_S
        if limit is not None and now - began > limit + TIMEOUT_GRACE_S:
            log.warning("point %s of job %s ran past %g s: its worker is ended",
                        f.key[:12], f.job_id, limit)
            f.killed = True
            f.task.kill({"ok": False, "error": f"timeout: the point ran past {limit:g} s "
                                               "(CRACKSCOPE_POINT_TIMEOUT_S)"})
        elif f.cancel_at is not None and now - f.cancel_at > CANCEL_GRACE_S:
            log.warning("point %s did not stop %g s after its cancel: its worker is "
                        "ended", f.key[:12], CANCEL_GRACE_S)
            f.killed = True
            f.task.kill({"ok": False, "cancelled": True})
