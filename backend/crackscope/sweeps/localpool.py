"""The local pool: worker processes of crackscope's own (forkserver, else spawn), each
running one point at a time sent through its pipe.  Cancel and progress go through shared
``multiprocessing.Array`` slots handed to each worker at start (the only way to share them
under spawn or forkserver); a point's worker can be killed and replaced (a hung point, a
cancel it does not heed) without touching the others' points; each worker ends with the
server however the server ends (a watchdog thread polls its pid)."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import threading
import time
from dataclasses import dataclass

from .pointtask import Executor, Task, WorkerDied, compute_point

_FLAGS = None     # multiprocessing.Array('b'): cancel flag per slot
_PROGRESS = None  # multiprocessing.Array('d'): progress per slot
_BEGAN = None     # multiprocessing.Array('d'): time.monotonic() the slot's point began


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


def _pool_init(flags, progress, began, threads: int, server_pid: int | None = None) -> None:
    global _FLAGS, _PROGRESS, _BEGAN
    _FLAGS, _PROGRESS, _BEGAN = flags, progress, began
    if server_pid is not None:
        exit_with(server_pid)
    try:
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    except Exception:  # pragma: no cover - numba missing threads layer
        pass


def _pool_task(params: dict, accuracy: str, slot: int, timeout_s: float | None) -> dict:
    def cancel() -> bool:
        if not _BEGAN[slot]:  # the first poll: the kernels are loaded, the point steps
            _BEGAN[slot] = time.monotonic()  # one clock for all processes (CLOCK_MONOTONIC)
        return bool(_FLAGS[slot])

    def progress(f: float) -> None:
        _PROGRESS[slot] = f

    return compute_point(params, accuracy, cancel, progress, timeout_s)


def _worker_main(conn, flags, progress, began, threads: int, server_pid: int) -> None:
    """A pool worker: run the points the parent sends, one at a time, until told to stop
    (``None``) or its pipe closes."""
    _pool_init(flags, progress, began, threads, server_pid)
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
        self._began = self._ctx.Array("d", self._nslots, lock=False)
        self._free = list(range(self._nslots))
        self._lock = threading.Lock()
        self._idle: list[_Worker] = []
        self._workers: set[_Worker] = set()  # alive, idle or busy
        self._closed = False
        self._threads = max(1, (os.cpu_count() or 1) // self.workers)

    def _spawn(self) -> _Worker:
        mine, theirs = self._ctx.Pipe()
        proc = self._ctx.Process(target=_worker_main, name="crackscope-worker", daemon=True,
                                 args=(theirs, self._flags, self._prog, self._began, self._threads,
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
            self._began[slot] = 0.0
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

        def began() -> float | None:
            return float(self._began[slot]) or None

        return Task(fut, cancel, lambda: float(self._prog[slot]), release, kill, began)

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
