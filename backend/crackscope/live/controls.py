"""What each control message does to a live session: ``ControlHandler`` holds the run it
builds (``work.LiveRun``) and a table from message type to handler.

A handler returns False when the message needs no ack; a ValueError or
TypeError it raises goes back to the client as an ``error`` message.
"""

from __future__ import annotations

import logging
import math
from typing import Callable

from ..accuracy import PRESETS
from ..observers.frames import LabWindow, Viewport
from ..params import DEFAULT_MAX_BEADS, RunParams
from ..scene import check_preset_label, load_preset, scene_to_run
from ..stepper import Effects, Simulation, Window
from . import messages as M
from .output import LiveOutput
from .work import STEP_TIMEOUT, LiveRun

log = logging.getLogger("crackscope.live")

#: messages a session takes before it has a simulation
WITHOUT_SIMULATION = ("start", "view", "ping")


def needs_simulation(kind: str) -> str | None:
    """Why a control message cannot be applied without a simulation, or None."""
    if kind in WITHOUT_SIMULATION:
        return None
    return f"{kind!r} needs a running simulation: send 'start' first"


def check_eps0(p: RunParams, eps0: float) -> None:
    if eps0 >= p.eps_c:
        raise ValueError(f"eps0={eps0:g} must be below eps_c={p.eps_c:g}: at eps_c every "
                         "crack-layer bond reaches threshold at once (V diverges)")


class ControlHandler:
    """Applies control messages: builds the run (start, reset) and acts on it."""

    def __init__(self, out: LiveOutput, *, default_accuracy: str, clock: Callable[[], float],
                 memory_budget: float | None = None, pick_threads: bool = True,
                 max_beads: int = DEFAULT_MAX_BEADS):
        self.out = out
        self.default_accuracy = default_accuracy
        self.clock = clock
        self.memory_budget = memory_budget
        self.pick_threads = pick_threads
        self.max_beads = max_beads
        self.run: LiveRun | None = None
        self.effects = Effects()
        self.speed = 1.0
        self.table: dict[str, Callable] = {
            "start": self.start, "view": self.view, "ping": self.ping,
            "set_eps0": self.set_eps0, "pause": self.pause, "resume": self.resume,
            "step": self.step, "reset": self.reset, "speed": self.set_speed}

    @property
    def state(self) -> str:
        return "idle" if self.run is None else self.run.state

    def handle(self, msg) -> None:
        """Apply one control message; a failure becomes an error message, not a dead run."""
        try:
            why = needs_simulation(msg.type) if self.run is None else None
            if why is not None:
                raise ValueError(why)
            if self.table[msg.type](msg) is not False:
                self.out.force_frame = True
                self.out.send(M.Ack(of=msg.type, state=self.state))
        except (ValueError, TypeError, ArithmeticError) as exc:  # overflow: a bad value too
            message, detail = M.describe_error(exc)
            self.out.send(M.Error(message=message, detail=detail))
        except Exception as exc:  # a bug: report it and keep the session usable
            log.exception("live control %s failed", getattr(msg, "type", msg))
            self.out.send(M.Error(message=f"internal error on {msg.type!r}: {exc!r}"))

    def start(self, msg: M.Start) -> None:
        if msg.params is not None and msg.scene is not None:
            raise ValueError("start takes either params or scene, not both")
        if msg.scene is not None and msg.preset is not None:
            raise ValueError("preset: labels a start by params; a start by scene names its scene")
        if msg.scene:
            params, self.effects, _ = scene_to_run(load_preset(msg.scene))
        else:
            params, self.effects = RunParams.limited(self.max_beads, **(msg.params or {})), Effects()
            if msg.preset is not None:
                check_preset_label(msg.preset, params)
        if msg.viewport is not None:
            self.out.vp = msg.viewport
        self._build(params, PRESETS[msg.accuracy or self.default_accuracy],
                    msg.scene or msg.preset, paused=msg.paused)

    def view(self, msg: M.SetView) -> bool:
        self.out.vp = Viewport(**msg.model_dump(exclude={"type"}))
        self.out.lab = LabWindow()
        self.out.force_frame = True
        return False  # no ack: the next frame answers

    def ping(self, msg: M.Ping) -> bool:
        self.out.send(M.Ack(of="ping", state=self.state))
        return False

    def set_eps0(self, msg: M.SetEps0) -> None:
        check_eps0(self.run.sim.p, msg.eps0)
        self.run.set_eps0(msg.eps0)

    def pause(self, msg: M.Pause) -> None:
        if self.run.state == "running":
            self.run.state = "paused"
        self.run.step_left = 0

    def resume(self, msg: M.Resume) -> None:
        if self.run.state == "paused":
            self.run.state = "running"

    def step(self, msg: M.Step) -> None:
        run = self.run
        if run.state == "running":
            run.state = "paused"
        if run.state == "paused":
            run.step_left = msg.breaks
            run.step_deadline = self.clock() + STEP_TIMEOUT

    def reset(self, msg: M.Reset) -> None:
        run, scene = self.run, self.run.scene
        if scene and not math.isclose(run.sim.p.eps0, load_preset(scene).params.eps0,
                                      rel_tol=1e-9):
            scene = None  # its eps0 moved: the run is no longer the preset
        self._build(run.sim.p, run.acc, scene, paused=run.state == "paused")

    def set_speed(self, msg: M.Speed) -> None:
        self.speed = msg.factor
        self.run.speed = msg.factor

    def _build(self, p: RunParams, acc, scene: str | None, *, paused: bool) -> None:
        check_eps0(p, p.eps0)
        segments = 0
        if self.run is not None:
            self.run.end_segment()
            segments = self.run.segments
        sim = Simulation(p, dt_frac=acc.dt_frac, dtype=acc.np_dtype,
                         window=acc.window or Window(),  # live runs are always windowed
                         effects=self.effects, memory_budget=self.memory_budget,
                         pick_threads=self.pick_threads)  # refused before allocating
        self.out.new_run()
        self.run = LiveRun(sim, acc, scene=scene, out=self.out, clock=self.clock,
                           segments=segments, paused=paused, speed=self.speed)
        self.out.send(M.Started(params=p.model_dump(), accuracy=acc.name, scene=scene,
                                derived=self._derived()))

    def _derived(self) -> dict[str, float]:
        sim = self.run.sim
        p = sim.p
        return {"k": p.k, "tau": p.tau, "V0": p.V0, "G0": p.G0, "G_over_G0": p.G_over_G0,
                "n": p.n, "crack_row": p.crack_row, "dt": sim.dt,
                "window_columns": sim.columns_held, "lower_bound": p.lower_bound_G_over_G0(),
                "relaxation_time": p.relaxation_time, "lattice_speed": p.lattice_speed,
                "frame_rate": self.out.frame_rate}
