"""What runs a point and what the job runner holds of it: ``compute_point`` (the worker
side, a plain function any worker process can import), the outcome it returns, and the
``Task``/``Executor`` interface that every executor (``localpool``, Dask) gives.

Outcomes::

    {"ok": True,  "result": RunResult.to_dict()}
    {"ok": False, "cancelled": True}
    {"ok": False, "error": "timeout: ..."}

Any other failure arrives as the future's exception (``WorkerDied``: the process running
the point ended without an outcome).
"""

from __future__ import annotations

import concurrent.futures as cf
import time
from dataclasses import dataclass
from typing import Callable


def compute_point(params: dict, accuracy: str, cancel: Callable[[], bool],
                  progress: Callable[[float], None] | None = None,
                  timeout_s: float | None = None) -> dict:
    """Run one point (``params``: ``spec.point_params``); an outcome dict (see the
    module docstring)."""
    from ..params import RunParams
    from ..run import Cancelled, run_point
    from ..settings import get_settings

    settings = get_settings()
    t0 = time.monotonic()
    timed_out = [False]

    def stop() -> bool:
        if timeout_s is not None and time.monotonic() - t0 > timeout_s:
            timed_out[0] = True
            return True
        return cancel()

    try:
        fields = {k: v for k, v in params.items() if k != "start"}
        r = run_point(RunParams.limited(settings.max_beads, **fields), accuracy,
                      progress=progress, cancel=stop, start=params.get("start"),
                      memory_budget=settings.memory_budget, pick_threads=settings.pick_threads)
    except Cancelled:
        if timed_out[0]:
            return {"ok": False, "error": f"timeout: the point ran past {timeout_s:g} s "
                                          "(CRACKSCOPE_POINT_TIMEOUT_S)"}
        return {"ok": False, "cancelled": True}
    return {"ok": True, "result": r.to_dict()}


class WorkerDied(RuntimeError):
    """The process running a point ended without an outcome (killed, out of memory)."""


@dataclass
class Task:
    future: cf.Future
    cancel: Callable[[], None]
    progress: Callable[[], float | None] = lambda: None
    release: Callable[[], None] = lambda: None
    #: end the point now, whatever it does (a hung worker): the future gets ``outcome``
    kill: Callable[[dict], None] = lambda outcome: None
    #: when the point began stepping in its worker (time.monotonic()), None: not yet or unseen
    began: Callable[[], float | None] = lambda: None


class Executor:
    name = "executor"
    capacity = 1  # points worth keeping in flight

    def submit(self, params: dict, accuracy: str, timeout_s: float | None = None) -> Task:
        raise NotImplementedError

    def close(self) -> None:
        pass

    def describe(self) -> dict:
        return {"kind": self.name, "capacity": self.capacity}
