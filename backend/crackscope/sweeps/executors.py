"""Where points run: the local process pool (``localpool``) or a Dask cluster, behind one
interface (``pointtask``).

``Executor.submit(params, accuracy, timeout_s)`` returns a :class:`Task`: a
``concurrent.futures.Future`` whose result is an outcome dict, a ``cancel()`` that stops
the running point promptly, ``progress()`` (a fraction, or None where the executor cannot
see inside the point) and ``kill(outcome)``, which ends the point now (its worker process,
on the local pool).  The job runner only sees this interface.

Cancellation reaches the running point through ``run_point``'s ``cancel`` callback,
which the engine polls between compiled chunks (about 0.1–0.3 s): on the local pool a
shared flag per slot, on Dask a ``distributed.Event`` named per task, polled at most every
0.25 s.
"""

from __future__ import annotations

import concurrent.futures as cf
import time
import uuid

from .localpool import LocalPoolExecutor, exit_with, process_alive  # noqa: F401
from .pointtask import Executor, Task, WorkerDied, compute_point  # noqa: F401

#: polls of a Dask cancel event, at most this often (seconds)
DASK_POLL_S = 0.25
#: how long to wait for a Dask scheduler at start (seconds)
DASK_CONNECT_TIMEOUT_S = 20.0


def _dask_task(params: dict, accuracy: str, event_name: str, timeout_s: float | None) -> dict:
    from distributed import Event

    ev = Event(event_name)
    last = [0.0, False]

    def cancel() -> bool:
        now = time.monotonic()
        if not last[1] and now - last[0] >= DASK_POLL_S:
            last[0] = now
            try:
                last[1] = ev.is_set()
            except Exception:
                pass
        return last[1]

    return compute_point(params, accuracy, cancel, None, timeout_s)


class DaskExecutor(Executor):
    """Points as tasks on a Dask distributed cluster (``distributed.Client(address)``)."""

    name = "dask"

    def __init__(self, address: str, capacity: int | None = None,
                 timeout: float | None = None):
        from distributed import Client

        self.address = address
        self.client = Client(address, timeout=timeout or DASK_CONNECT_TIMEOUT_S,
                             set_as_default=False)
        if capacity is None:
            info = self.client.scheduler_info()
            capacity = sum(w.get("nthreads", 1) for w in info.get("workers", {}).values())
        self.capacity = max(1, capacity)

    def submit(self, params: dict, accuracy: str, timeout_s: float | None = None) -> Task:
        from distributed import Event

        name = f"crackscope-cancel-{uuid.uuid4().hex}"
        dfut = self.client.submit(_dask_task, params, accuracy, name, timeout_s, pure=False,
                                  key=f"crackscope-point-{uuid.uuid4().hex}")
        out: cf.Future = cf.Future()
        out.set_running_or_notify_cancel()

        def done(f) -> None:
            if out.done():
                return  # killed already
            try:
                out.set_result(f.result())
            except BaseException as exc:  # noqa: BLE001 - forwarded to the runner
                try:
                    out.set_exception(exc)
                except cf.InvalidStateError:
                    pass

        dfut.add_done_callback(done)

        was_set = [False]

        def cancel() -> None:
            try:
                Event(name, client=self.client).set()
                was_set[0] = True
            except Exception:
                dfut.cancel()

        def release() -> None:
            # a set Event lives on the scheduler until cleared (clearing deletes it)
            if was_set[0]:
                try:
                    Event(name, client=self.client).clear()
                except Exception:
                    pass

        def kill(outcome: dict) -> None:
            # a Dask worker's thread cannot be killed: the task is dropped, its slot freed
            dfut.cancel()
            if not out.done():
                out.set_result(outcome)

        return Task(out, cancel, lambda: None, release, kill)  # cancel() holds dfut

    def close(self) -> None:
        try:
            self.client.close(timeout=5)
        except Exception:
            pass

    def describe(self) -> dict:
        return {"kind": self.name, "capacity": self.capacity, "address": self.address}


def make_executor(dask_address: str | None = None, workers: int | None = None) -> Executor:
    """Dask when an address is given, else the local pool."""
    if dask_address:
        return DaskExecutor(dask_address)
    return LocalPoolExecutor(workers)
