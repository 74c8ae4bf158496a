"""A live session: one running lattice streamed to one browser.

The simulation runs in its own thread (the compiled kernels release the GIL);
the event loop only moves messages.  Between the two sits an ``Outbox``:

* must-arrive messages (breaks, points, stop reasons, errors, acks) in a
  bounded FIFO: when it is full the simulation thread waits, so a client that
  stops reading pauses its own run instead of growing the server's memory;
* replaceable messages (the latest stats and tip profile) in one slot per kind;
* the latest binary frame in one slot: a newer frame replaces an unsent one.

Frames are made at most ``frame_rate`` times a second, and at once after a
control message, so a changed ``eps0`` shows in the next frame.  Live runs
always use a moving window: the lattice is an unbounded strip and a live run
never stops at an edge.
"""

from __future__ import annotations

import importlib
import logging
import math
import queue
import threading
import time
from collections import deque
from typing import Callable

import numpy as np

from . import kernels as K
from .accuracy import PRESETS, Accuracy
from .lattice import rescale_strain
from .observers.frames import encode_frame
from .api import schemas as S
from .observers.tip import NO_FIT, SpeedFit, fit_speed
from .params import RunParams
from .run import ARREST_RELAXATION_TIMES, BLOCK_L
from .stepper import Effects, Simulation, Window

log = logging.getLogger("crackscope.live")

#: Classroom presets (the front end's ``frontend/src/scenes.js`` holds the same data).
CLASSROOM_SCENES: dict[str, dict] = {
    "slow": {"label": "Slow, parabolic tip", "params": {"eps0": 0.07},
             "note": "G/G0 = 0.04: a slow crack whose tip stays near-parabolic"},
    "mid": {"label": "Scaling regime", "params": {"eps0": 0.2},
            "note": "G/G0 = 0.33: in the middle of the V ~ G regime"},
    "fast": {"label": "Fast, sharp tip", "params": {"eps0": 0.345},
             "note": "G/G0 = 0.97: two parallel faces about eps_c*d apart"},
    "arrest": {"label": "Below the lower bound (arrests)",
               "params": {"L": 100.0, "W": 800.0, "a0": 200.0, "eps0": 0.0429},
               "note": "G/G0 = 1.5 d/L, below 2.4 d/L: the crack does not run"},
    "upper": {"label": "At the upper bound", "params": {"eps0": 0.349},
              "note": "G/G0 = 0.994: V grows without bound as G/G0 -> 1"},
}

STATS_EVERY = 0.1         # s between stats messages
PROFILE_EVERY = 1.0       # s between tip-profile captures
CHUNK_TARGET = 0.008      # s of compiled work between looks at the controls
BREAKS_FLUSH = 2000       # breaks per batch at most
HISTORY_MAX = 50_000      # tip-history points kept for the V fit
POINT_REFRESH = 3.0       # s between refreshed (non-final) V-G points


def resolve_scene(name: str) -> tuple[dict, Effects]:
    """(RunParams fields, effects) of a named scene: the classroom set, else a
    preset of ``crackscope.scene`` (its effects too; the live run stays windowed)."""
    if name in CLASSROOM_SCENES:
        return dict(CLASSROOM_SCENES[name]["params"]), Effects()
    modname = f"{__package__}.scene"
    try:  # the scenes module; optional
        scene_mod = importlib.import_module(modname)
    except ModuleNotFoundError as exc:
        if exc.name != modname:
            raise
        scene_mod = None
    known = list(CLASSROOM_SCENES)
    if scene_mod is not None:
        names = scene_mod.preset_names()
        known += names
        if name in names:
            params, effects, _acc = scene_mod.scene_to_run(scene_mod.load_preset(name))
            return params.model_dump(), effects
    raise ValueError(f"unknown scene {name!r}; known: {', '.join(known)}")


def warm_up() -> None:
    """Compile (or load from the disk cache) the kernels for both live dtypes."""
    p = RunParams(L=8, W=24, a0=6, eps0=0.3)
    for dtype in (np.float32, np.float64):
        sim = Simulation(p, dtype=dtype, window=Window(2.0, 1.0))
        sim.advance(max_steps=50)
        sim.advance(max_steps=5, stop_on_tip=True)
        encode_frame(sim, S.Viewport(), seq=0)


def take_events(sim: Simulation) -> np.ndarray:
    """Break events since the last call (and forget them: a live run is endless)."""
    ev = sim.events()
    sim._events.clear()  # the Simulation keeps every event; a live session must not
    return ev


# -- the outbox between the simulation thread and the event loop --------------
class Outbox:
    """Bounded must-arrive FIFO plus replace-latest slots; see the module doc."""

    def __init__(self, limit: int, wake: Callable[[], None]):
        self._cv = threading.Condition()
        self._must: deque[str] = deque()
        self._latest: dict[str, str] = {}
        self._frame: bytes | None = None
        self._wake = wake
        self._wake_pending = False
        self.limit = limit
        self.closed = False
        self.frames_replaced = 0
        self.frames_put = 0
        self.max_must = 0

    def _poke(self) -> None:
        if not self._wake_pending:
            self._wake_pending = True
            self._wake()

    def put_must(self, text: str, *, block: bool = True) -> bool:
        """Queue a message that must arrive; waits while the queue is full."""
        with self._cv:
            while block and len(self._must) >= self.limit and not self.closed:
                self._cv.wait(0.25)
            if self.closed:
                return False
            self._must.append(text)
            self.max_must = max(self.max_must, len(self._must))
            self._poke()
            return True

    def has_room(self) -> bool:
        with self._cv:
            return len(self._must) < self.limit

    def put_latest(self, key: str, text: str) -> None:
        with self._cv:
            self._latest[key] = text
            self._poke()

    def put_frame(self, data: bytes) -> None:
        with self._cv:
            if self._frame is not None:
                self.frames_replaced += 1
            self._frame = data
            self.frames_put += 1
            self._poke()

    def take(self) -> list[tuple[str, str | bytes]]:
        """Everything waiting: must-arrive first (in order), then latest, then the frame."""
        with self._cv:
            out: list[tuple[str, str | bytes]] = [("text", t) for t in self._must]
            self._must.clear()
            out += [("text", t) for t in self._latest.values()]
            self._latest.clear()
            if self._frame is not None:
                out.append(("bytes", self._frame))
                self._frame = None
            self._wake_pending = False
            self._cv.notify_all()
            return out

    def pending(self) -> tuple[int, int, int]:
        """(must-arrive messages, latest slots, frame bytes) waiting now."""
        with self._cv:
            return len(self._must), len(self._latest), len(self._frame or b"")

    def close(self) -> None:
        with self._cv:
            self.closed = True
            self._cv.notify_all()


# -- the session ------------------------------------------------------------------
class LiveSession:
    """One live simulation, driven by control messages, feeding an Outbox."""

    def __init__(self, *, frame_rate: float = 30.0, queue_limit: int = 64,
                 default_accuracy: str = "preview", wake: Callable[[], None] = lambda: None):
        self.frame_rate = frame_rate
        self.default_accuracy = default_accuracy
        self.outbox = Outbox(queue_limit, wake)
        self.controls: queue.SimpleQueue = queue.SimpleQueue()
        self.frames_sent = 0
        self.bytes_sent = 0
        self._closed = threading.Event()
        self._thread = threading.Thread(target=self._main, name="crackscope-live", daemon=True)
        # simulation-thread state
        self.sim: Simulation | None = None
        self.p: RunParams | None = None
        self.acc: Accuracy | None = None
        self.scene: str | None = None
        self.effects = Effects()
        self.state = "idle"
        self.vp = S.Viewport()
        self.speed = 1.0
        self.step_left = 0
        self.step_deadline = 0.0
        self.seq = 0
        self.segment = 0
        self.points = 0
        self.error: BaseException | None = None

    # -- event-loop side -------------------------------------------------------
    def start(self) -> None:
        self._thread.start()

    def submit(self, msg) -> None:
        self.controls.put(msg)

    def close(self) -> None:
        self._closed.set()
        self.outbox.close()
        self.controls.put(None)

    def join(self, timeout: float | None = None) -> None:
        self._thread.join(timeout)

    @property
    def alive(self) -> bool:
        return self._thread.is_alive()

    # -- simulation thread -------------------------------------------------------
    def _send(self, msg) -> None:
        self.outbox.put_must(msg.model_dump_json())

    def _main(self) -> None:
        try:
            self._loop()
        except BaseException as exc:  # report, never die silently
            self.error = exc
            self.outbox.put_must(S.Error(message=f"live session failed: {exc!r}").model_dump_json(),
                                 block=False)
            raise

    def _loop(self) -> None:
        self._chunk = 16
        self._force_frame = False
        self._last_frame = self._last_stats = self._last_profile = 0.0
        self._last_point = 0.0
        self._fps_t, self._fps_n, self.fps = time.perf_counter(), 0, 0.0
        self._steps_rate = 0.0
        while not self._closed.is_set():
            running = self.state == "running" or self.step_left > 0
            self._drain_controls(block=not running and not self._force_frame)
            if self._closed.is_set():
                return
            running = self.sim is not None and (self.state == "running" or self.step_left > 0)
            if running:
                self._work()
            now = time.perf_counter()
            if self.sim is not None and (self._force_frame or now - self._last_frame
                                         >= 1.0 / self.frame_rate):
                self._frame(now)
            if self.sim is not None and now - self._last_stats >= STATS_EVERY:
                self._stats(now)

    def _drain_controls(self, block: bool) -> None:
        first = True
        while True:
            try:
                if block and first:
                    msg = self.controls.get(timeout=0.25)
                else:
                    msg = self.controls.get_nowait()
            except queue.Empty:
                return
            first = False
            if msg is None:
                return
            self._requeue(msg)

    def _apply(self, msg) -> None:
        kind = msg.type
        if kind == "start":
            self._start(msg)
        elif kind == "view":
            self.vp = S.Viewport(**msg.model_dump(exclude={"type"}))
            self._force_frame = True
            return
        elif kind == "ping":
            self._send(S.Ack(of="ping", state=self.state))
            return
        elif self.sim is None:
            raise ValueError(f"{kind!r} needs a running simulation: send 'start' first")
        elif kind == "set_eps0":
            self._set_eps0(msg.eps0)
        elif kind == "pause":
            if self.state == "running":
                self.state = "paused"
            self.step_left = 0
        elif kind == "resume":
            if self.state == "paused":
                self.state = "running"
        elif kind == "step":
            if self.state == "running":
                self.state = "paused"
            if self.state == "paused":
                self.step_left = msg.breaks
                self.step_deadline = time.perf_counter() + 2.0
        elif kind == "reset":
            self._build(self.p, paused=self.state == "paused")
        elif kind == "speed":
            self.speed = msg.factor
        self._force_frame = True
        self._send(S.Ack(of=kind, state=self.state))

    def _start(self, msg: S.Start) -> None:
        if msg.params is not None and msg.scene is not None:
            raise ValueError("start takes either params or scene, not both")
        if msg.scene:
            values, self.effects = resolve_scene(msg.scene)
        else:
            values, self.effects = dict(msg.params or {}), Effects()
        p = RunParams(**values)
        acc = PRESETS[msg.accuracy or self.default_accuracy]
        if msg.viewport is not None:
            self.vp = msg.viewport
        self.acc = acc
        self.scene = msg.scene
        self._build(p, paused=msg.paused)

    def _check_eps0(self, p: RunParams, eps0: float) -> None:
        if eps0 >= p.eps_c:
            raise ValueError(f"eps0={eps0:g} must be below eps_c={p.eps_c:g}: at eps_c every "
                             "crack-layer bond reaches threshold at once (V diverges)")

    def _build(self, p: RunParams, *, paused: bool) -> None:
        self._check_eps0(p, p.eps0)
        if self.sim is not None:
            self._end_segment()
        window = self.acc.window or Window()  # live runs are always windowed
        self.sim = Simulation(p, dt_frac=self.acc.dt_frac, dtype=self.acc.np_dtype,
                              window=window, effects=self.effects)
        self.p = p
        self.state = "paused" if paused else "running"
        self.step_left = 0
        self._breaks: list[list[float]] = []
        self._prev_tip = self.sim.tip_count
        self._chunk = 16
        self._new_segment()
        self._force_frame = True
        self._last_profile = time.perf_counter()
        self._send(S.Started(params=p.model_dump(), accuracy=self.acc.name, scene=self.scene,
                             derived=self._derived()))

    def _derived(self) -> dict[str, float]:
        p, sim = self.p, self.sim
        return {"k": p.k, "tau": p.tau, "V0": p.V0, "G0": p.G0, "G_over_G0": p.G_over_G0,
                "n": p.n, "crack_row": p.crack_row, "dt": sim.dt,
                "window_columns": sim.state.nc, "lower_bound": p.lower_bound_G_over_G0(),
                "relaxation_time": p.relaxation_time, "lattice_speed": p.lattice_speed,
                "frame_rate": self.frame_rate}

    def _set_eps0(self, eps0: float) -> None:
        self._check_eps0(self.p, eps0)
        self._end_segment()
        self.p = self.p.with_(eps0=eps0)
        rescale_strain(self.sim.state, eps0)
        self.sim.p = self.p
        if self.state == "arrested":
            self.state = "running"
        self._new_segment()

    # -- segments: one eps0 held steady, one V-G point ------------------------
    def _new_segment(self) -> None:
        self.segment += 1
        self._seg_t = [np.array([self.sim.t])]
        self._seg_x = [np.array([self.sim.x_tip])]
        self._seg_n = 1
        self._t_last_tip = self.sim.t
        self._fit: SpeedFit = NO_FIT
        self._steady = False
        self._point_sent = False
        self._last_fit = 0.0

    def _end_segment(self) -> None:
        if self._steady or self.state == "arrested":
            self._refit()
            self._point(final=True)

    def _refit(self) -> None:
        t = np.concatenate(self._seg_t)
        x = np.concatenate(self._seg_x)
        self._seg_t, self._seg_x = [t[-HISTORY_MAX:]], [x[-HISTORY_MAX:]]
        self._seg_n = len(self._seg_t[0])
        block = max(4.0 * self.p.d, BLOCK_L * self.p.L)
        fit = fit_speed(t, x, block=block) if len(t) > 8 else NO_FIT
        self._fit = fit
        tol = self.acc.steady_tol or 0.003
        self._steady = (fit.blocks >= 8 and fit.rel_err < tol
                        and abs(fit.drift) < 2.0 * tol + 4.0 * fit.rel_err)

    def _point(self, *, final: bool) -> None:
        p = self.p
        arrested = self.state == "arrested"
        V = 0.0 if arrested else self._fit.V
        err = 0.0 if arrested else self._fit.V_err
        if not math.isfinite(V):
            return
        self._send(S.Point(segment=self.segment, eps0=p.eps0, G_over_G0=p.G_over_G0, V=V,
                           V_err=err if math.isfinite(err) else 0.0, V_over_V0=V / p.V0,
                           arrested=arrested, final=final,
                           params={k: v for k, v in p.model_dump().items()}))
        self._point_sent = True
        self.points += 1

    # -- work ---------------------------------------------------------------------
    def _work(self) -> None:
        sim = self.sim
        stepping = self.step_left > 0
        t0 = time.perf_counter()
        code = sim.advance(max_steps=self._chunk, stop_on_tip=stepping)
        el = time.perf_counter() - t0
        self._steps_rate = 0.8 * self._steps_rate + 0.2 * (self._chunk / max(el, 1e-9))
        if el > 0:
            self._chunk = int(min(max(self._chunk * min(CHUNK_TARGET / el, 4.0), 1), 1 << 20))
        self._events()
        if code == K.STOP_NONFINITE:
            self.state = "stopped"
            self._send(S.Stopped(reason="non_finite",
                                 message=f"non-finite displacement at t={sim.t:.6g}"))
            return
        if stepping and (code == K.STOP_TIP_BREAK or time.perf_counter() > self.step_deadline):
            self.step_left -= 1 if code == K.STOP_TIP_BREAK else self.step_left
            self._force_frame = self._force_frame or self.step_left == 0
        if sim.t - self._t_last_tip > ARREST_RELAXATION_TIMES * self.p.relaxation_time:
            self._refit()
            self.state = "arrested"
            self.step_left = 0
            self._point(final=True)
            self._steady = False
            self._send(S.Stopped(reason="arrested", message=(
                f"no tip advance for {sim.t - self._t_last_tip:.4g} time units "
                f"({ARREST_RELAXATION_TIMES:g} strip relaxation times): the crack arrested at "
                f"G/G0={self.p.G_over_G0:.4g} (lower bound 2.4 d/L = "
                f"{self.p.lower_bound_G_over_G0():.4g})")))
            return
        now = time.perf_counter()
        if self.state == "running" and now - self._last_profile >= PROFILE_EVERY:
            self._last_profile = now
            self._profile()
        if self.speed < 1.0:
            pause = el * (1.0 / self.speed - 1.0)
            try:  # sleep, but wake for a control message
                msg = self.controls.get(timeout=min(pause, 0.5))
            except queue.Empty:
                pass
            else:
                self.controls.put(msg) if msg is None else self._requeue(msg)

    def _requeue(self, msg) -> None:
        """Apply one control message; a failure becomes an error message, not a dead run."""
        try:
            self._apply(msg)
        except (ValueError, TypeError) as exc:
            message, detail = S.describe_error(exc)
            self._send(S.Error(message=message, detail=_jsonable(detail)))
        except Exception as exc:  # a bug: report it and keep the session usable
            log.exception("live control %s failed", getattr(msg, "type", msg))
            self._send(S.Error(message=f"internal error on {msg.type!r}: {exc!r}"))

    def _events(self) -> None:
        ev = take_events(self.sim)
        if not len(ev):
            return
        tips = ev[:, K.EV_TIP]
        prev = np.concatenate(([self._prev_tip], tips[:-1]))
        moved = tips != prev
        if moved.any():
            self._seg_t.append(ev[moved, K.EV_T].copy())
            self._seg_x.append(tips[moved] * self.p.d)
            self._seg_n += int(moved.sum())
            self._t_last_tip = float(ev[moved, K.EV_T][-1])
            self._prev_tip = int(tips[-1])
        if self._seg_n > 2 * HISTORY_MAX:
            self._refit()
        rows = ev[:, [K.EV_T, K.EV_KIND, K.EV_COL, K.EV_ROW, K.EV_TIP]]
        self._breaks.extend(rows.tolist())
        if len(self._breaks) >= BREAKS_FLUSH:
            self._flush_breaks()

    def _flush_breaks(self) -> None:
        while self._breaks:
            batch, self._breaks = self._breaks[:BREAKS_FLUSH], self._breaks[BREAKS_FLUSH:]
            self._send(S.Breaks(items=batch))

    def _profile(self) -> None:
        """Capture the crack-layer opening just before and just after a tip break.

        'Before' is at most an eighth of the mean time between tip breaks ahead
        of the break, 'after' the same time after it.  Both are given on one
        axis: x = 0 is the crack-layer bond that broke, negative behind it."""
        sim, p = self.sim, self.p
        V = self._fit.V if math.isfinite(self._fit.V) and self._fit.V > 0 else None
        per_break = (p.d / V / sim.dt) if V else 400.0
        k = int(min(max(per_break / 8.0, 1), 4000))
        deadline = time.perf_counter() + 0.05
        before = self._opening()
        while True:
            code = sim.advance(max_steps=k, stop_on_tip=True)
            if code == K.STOP_TIP_BREAK:
                break
            if code == K.STOP_NONFINITE or time.perf_counter() > deadline:
                self._events()
                return
            before = self._opening()
        ref = sim.tip_count - 1  # global column of the bond that just broke
        sim.advance(max_steps=k)
        after = self._opening()
        self._events()
        lo = max(before[0], after[0], ref - max(8, p.n // 3))
        hi = min(before[0] + len(before[1]), after[0] + len(after[1]), ref + max(4, p.n // 8))
        if hi - lo < 2:
            return
        step = max(1, (hi - lo) // 400)
        cols = np.arange(lo, hi, step)
        ob = before[1][cols - before[0]]
        oa = after[1][cols - after[0]]
        self.outbox.put_latest("profile", S.Profile(
            t=sim.t, x=(cols - ref).astype(float).tolist(), before=ob.tolist(),
            after=oa.tolist(), G_over_G0=p.G_over_G0,
            V_over_V0=(V / p.V0) if V else None).model_dump_json())

    def _opening(self) -> tuple[int, np.ndarray]:
        """(global column of the first, opening / (eps_c d)) along the crack layer."""
        s, p = self.sim.state, self.p
        u = s.u
        op = (u[:, p.crack_row + 1] - u[:, p.crack_row]).astype(np.float64) / (p.eps_c * p.d)
        return s.col_offset, op

    # -- output --------------------------------------------------------------------------
    def _flags(self) -> int:
        f = 0
        if self.state == "paused":
            f |= S.FLAG_PAUSED
        if self.state == "arrested":
            f |= S.FLAG_ARRESTED
        return f

    def _frame(self, now: float) -> None:
        self.seq += 1
        self.outbox.put_frame(encode_frame(self.sim, self.vp, seq=self.seq, flags=self._flags()))
        self._last_frame = now
        self._force_frame = False

    def _stats(self, now: float) -> None:
        self._last_stats = now
        self._flush_breaks()
        if now - self._last_fit > 0.25 and self.state in ("running", "paused"):
            self._last_fit = now
            was = self._steady
            self._refit()
            if self._steady and (not was or not self._point_sent
                                 or now - self._last_point > POINT_REFRESH):
                self._last_point = now
                self._point(final=False)
        dt = now - self._fps_t
        if dt >= 1.0:
            self.fps = (self.frames_sent - self._fps_n) / dt
            self._fps_t, self._fps_n = now, self.frames_sent
        sim, p, fit = self.sim, self.p, self._fit
        V = fit.V if math.isfinite(fit.V) else None
        if self.state == "arrested":
            V = 0.0
        s, h = sim.breaks
        self.outbox.put_latest("stats", S.Stats(
            t=sim.t, x_tip=sim.x_tip, V=V,
            V_err=fit.V_err if V and math.isfinite(fit.V_err) else None,
            V_over_V0=V / p.V0 if V is not None else None, G_over_G0=p.G_over_G0,
            eps0=p.eps0, breaks_stretch=s, breaks_shear=h, steady=self._steady,
            state=self.state, segment=self.segment, fps=self.fps,
            steps_per_s=self._steps_rate).model_dump_json())


def _jsonable(detail):
    import json

    try:
        json.dumps(detail)
        return detail
    except (TypeError, ValueError):
        return str(detail)


class LiveRegistry:
    """The cap on simultaneous live simulations."""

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
