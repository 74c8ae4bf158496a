"""Where points run: a local process pool or a Dask cluster, behind one interface.

``Executor.submit(params, accuracy, timeout_s)`` returns a :class:`Task`: a
``concurrent.futures.Future`` whose result is an *outcome* dict, a ``cancel()``
that stops the running point promptly, and ``progress()`` (a fraction, or None where
the executor cannot see inside the point).  The job runner only sees this interface.

Outcomes (what the worker function returns)::

    {"ok": True,  "result": RunResult.to_dict()}
    {"ok": False, "cancelled": True}
    {"ok": False, "error": "timeout: ..."}

Any other failure arrives as the future's exception.

Cancellation reaches the running point through ``run_point``'s ``cancel`` callback,
which the engine polls between compiled chunks (about 0.1–0.3 s):

* local pool: a shared ``multiprocessing.Array`` of per-slot flags handed to each
  worker process at start (``initargs``, the only way to share it under spawn or
  forkserver); the parent sets the task's slot;
* Dask: a ``distributed.Event`` named per task, polled at most every 0.25 s.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import threading
import time
import uuid
from dataclasses import dataclass
from typing import Callable

#: polls of a Dask cancel event, at most this often (seconds)
DASK_POLL_S = 0.25
#: how long to wait for a Dask scheduler at start (seconds)
DASK_CONNECT_TIMEOUT_S = 20.0


# -- the worker side: plain functions that a worker process can import ------------
def compute_point(params: dict, accuracy: str, cancel: Callable[[], bool],
                  progress: Callable[[float], None] | None = None,
                  timeout_s: float | None = None) -> dict:
    """Run one point (``params``: ``spec.point_params``); an outcome dict (see the
    module docstring)."""
    from ..params import RunParams
    from ..run import Cancelled, run_point

    t0 = time.monotonic()
    timed_out = [False]

    def stop() -> bool:
        if timeout_s is not None and time.monotonic() - t0 > timeout_s:
            timed_out[0] = True
            return True
        return cancel()

    try:
        fields = {k: v for k, v in params.items() if k != "start"}
        r = run_point(RunParams(**fields), accuracy, progress=progress, cancel=stop,
                      start=params.get("start"))
    except Cancelled:
        if timed_out[0]:
            return {"ok": False, "error": f"timeout: the point ran past {timeout_s:g} s "
                                          "(CRACKSCOPE_POINT_TIMEOUT_S)"}
        return {"ok": False, "cancelled": True}
    return {"ok": True, "result": r.to_dict()}


_FLAGS = None     # multiprocessing.Array('b'): cancel flag per slot
_PROGRESS = None  # multiprocessing.Array('d'): progress per slot


#: How often a pool worker checks that the server that started it is alive (seconds).
WATCHDOG_S = 0.5


def process_alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, dead but not yet reaped, counts as gone)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except FileNotFoundError:
        return False
    except OSError:  # no /proc: ask the kernel
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True
        return True


def exit_with(server_pid: int) -> None:
    """End this worker process when the server process ends, however it ends (SIGKILL
    included): a daemon thread polls the server's pid.  (The pool's parent is the
    forkserver, which outlives the server while workers hold its pipe, so a parent-death
    signal would not fire.)"""

    def watch() -> None:
        while process_alive(server_pid):
            time.sleep(WATCHDOG_S)
        os._exit(0)

    threading.Thread(target=watch, name="crackscope-watchdog", daemon=True).start()


def _pool_init(flags, progress, threads: int, server_pid: int | None = None) -> None:
    global _FLAGS, _PROGRESS
    _FLAGS, _PROGRESS = flags, progress
    if server_pid is not None:
        exit_with(server_pid)
    try:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    except Exception:  # pragma: no cover - numba missing threads layer
        pass


def _pool_task(params: dict, accuracy: str, slot: int, timeout_s: float | None) -> dict:
    def cancel() -> bool:
        return bool(_FLAGS[slot])

    def progress(f: float) -> None:
        _PROGRESS[slot] = f

    return compute_point(params, accuracy, cancel, progress, timeout_s)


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


def _worker_main(conn, flags, progress, threads: int, server_pid: int) -> None:
    """A pool worker: run the points the parent sends, one at a time, until told to stop
    (``None``) or its pipe closes."""
    _pool_init(flags, progress, threads, server_pid)
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        try:
            outcome = _pool_task(*task)
        except Exception as exc:  # noqa: BLE001 - the point failed, the worker goes on
            outcome = {"ok": False, "error": f"{type(exc).__name__}: {exc}"[:2000]}
        conn.send(outcome)


# -- the interface ----------------------------------------------------------------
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


class Executor:
    name = "executor"
    capacity = 1  # points worth keeping in flight

    def submit(self, params: dict, accuracy: str, timeout_s: float | None = None) -> Task:
        raise NotImplementedError

    def close(self) -> None:
        pass

    def describe(self) -> dict:
        return {"kind": self.name, "capacity": self.capacity}


@dataclass(eq=False)
class _Worker:
    process: object
    conn: object
    killed_with: dict | None = None


class LocalPoolExecutor(Executor):
    """Worker processes of its own (forkserver, else spawn), one per core by default: a
    point's worker can be killed and replaced (a hung point, a cancel it does not heed)
    without touching the points of the others."""

    name = "local"
    #: how long close() waits for running points to heed their cancel flag (seconds)
    CLOSE_WAIT_S = 5.0

    def __init__(self, workers: int | None = None, context: str | None = None):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self.capacity = self.workers
        methods = mp.get_all_start_methods()
        self._ctx = mp.get_context(context or ("forkserver" if "forkserver" in methods
                                               else "spawn"))
        self._nslots = 2 * self.workers + 2
        self._flags = self._ctx.Array("b", self._nslots, lock=False)
        self._prog = self._ctx.Array("d", self._nslots, lock=False)
        self._free = list(range(self._nslots))
        self._lock = threading.Lock()
        self._idle: list[_Worker] = []
        self._workers: set[_Worker] = set()  # alive, idle or busy
        self._closed = False
        self._threads = max(1, (os.cpu_count() or 1) // self.workers)

    def _spawn(self) -> _Worker:
        mine, theirs = self._ctx.Pipe()
        proc = self._ctx.Process(target=_worker_main, name="crackscope-worker", daemon=True,
                                 args=(theirs, self._flags, self._prog, self._threads,
                                       os.getpid()))
        proc.start()
        theirs.close()
        worker = _Worker(proc, mine)
        with self._lock:
            self._workers.add(worker)
        return worker

    def submit(self, params: dict, accuracy: str, timeout_s: float | None = None) -> Task:
        with self._lock:
            if not self._free:
                raise RuntimeError("no free cancel slot: more tasks in flight than capacity")
            slot = self._free.pop()
            self._flags[slot] = 0
            self._prog[slot] = 0.0
        try:
            worker = self._take()
            worker.conn.send((params, accuracy, slot, timeout_s))
        except BaseException:
            with self._lock:
                self._free.append(slot)
            raise
        fut: cf.Future = cf.Future()
        fut.set_running_or_notify_cancel()
        threading.Thread(target=self._await, args=(worker, fut), daemon=True,
                         name="crackscope-point").start()
        released = [False]

        def release() -> None:
            with self._lock:
                if not released[0]:
                    released[0] = True
                    self._free.append(slot)

        def cancel() -> None:
            self._flags[slot] = 1

        def kill(outcome: dict) -> None:
            worker.killed_with = outcome
            worker.process.kill()

        return Task(fut, cancel, lambda: float(self._prog[slot]), release, kill)

    def _take(self) -> _Worker:
        with self._lock:
            while self._idle:
                worker = self._idle.pop()
                if worker.process.is_alive():
                    return worker
        return self._spawn()

    def _await(self, worker: _Worker, fut: cf.Future) -> None:
        """Wait for the point's outcome or its worker's end; the worker goes back idle."""
        from multiprocessing.connection import wait

        outcome = None
        wait([worker.conn, worker.process.sentinel])
        try:
            if worker.killed_with is None and worker.conn.poll():
                outcome = worker.conn.recv()
        except (EOFError, OSError):
            outcome = None
        with self._lock:
            if outcome is not None and not self._closed:
                self._idle.append(worker)
                fut.set_result(outcome)
                return
            self._workers.discard(worker)
        worker.process.join(5)
        worker.conn.close()
        if worker.killed_with is not None:
            fut.set_result(worker.killed_with)
        else:
            fut.set_exception(WorkerDied(f"the worker process ended (exit code "
                                         f"{worker.process.exitcode}) while running the point"))

    def close(self) -> None:
        with self._lock:
            self._closed = True
            idle, self._idle = self._idle, []
            workers = list(self._workers)
        for slot in range(self._nslots):
            self._flags[slot] = 1  # stop running points promptly
        for worker in idle:
            try:
                worker.conn.send(None)
            except OSError:
                pass
        t0 = time.monotonic()
        for worker in workers:
            worker.process.join(max(0.0, self.CLOSE_WAIT_S - (time.monotonic() - t0)))
            if worker.process.is_alive():
                worker.process.kill()
                worker.process.join(5)

    def describe(self) -> dict:
        return {"kind": self.name, "capacity": self.capacity, "workers": self.workers,
                "start_method": self._ctx.get_start_method()}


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
