"""What each control message does to a live session (mixed into ``LiveSession``).

A handler returns False when the message needs no ack; a ValueError or
TypeError it raises goes back to the client as an ``error`` message.
"""

from __future__ import annotations

import logging
import math

from ..accuracy import PRESETS
from ..lattice import rescale_strain
from ..observers.frames import LabWindow, Viewport
from ..params import RunParams
from ..scene import check_preset_label, load_preset, scene_to_run
from ..stepcontrol import StepController, prior_speed
from ..steperror import (OffLineBreaks, is_step_limited, single_run_sites_per_step,
                         stall_time)
from ..stepper import Effects, Simulation, Window
from . import messages as M
from .segment import Segment

log = logging.getLogger("crackscope.live")

STEP_TIMEOUT = 2.0        # s a 'step' may take before it gives up
#: messages a session takes before it has a simulation
WITHOUT_SIMULATION = ("start", "view", "ping")


def needs_simulation(kind: str) -> str | None:
    """Why a control message cannot be applied without a simulation, or None."""
    if kind in WITHOUT_SIMULATION:
        return None
    return f"{kind!r} needs a running simulation: send 'start' first"


class Controls:
    """The control-message handlers and the (re)building of the simulation."""

    def _handle(self, msg) -> None:
        """Apply one control message; a failure becomes an error message, not a dead run."""
        try:
            why = needs_simulation(msg.type) if self.sim is None else None
            if why is not None:
                raise ValueError(why)
            if getattr(self, f"_on_{msg.type}")(msg) is not False:
                self._force_frame = True
                self._send(M.Ack(of=msg.type, state=self.state))
        except (ValueError, TypeError, ArithmeticError) as exc:  # overflow: a bad value too
            message, detail = M.describe_error(exc)
            self._send(M.Error(message=message, detail=detail))
        except Exception as exc:  # a bug: report it and keep the session usable
            log.exception("live control %s failed", getattr(msg, "type", msg))
            self._send(M.Error(message=f"internal error on {msg.type!r}: {exc!r}"))

    def _on_start(self, msg: M.Start) -> None:
        if msg.params is not None and msg.scene is not None:
            raise ValueError("start takes either params or scene, not both")
        if msg.scene is not None and msg.preset is not None:
            raise ValueError("preset: labels a start by params; a start by scene names its scene")
        if msg.scene:
            params, self.effects, _ = scene_to_run(load_preset(msg.scene))
        else:
            params, self.effects = RunParams(**(msg.params or {})), Effects()
            if msg.preset is not None:
                check_preset_label(msg.preset, params)
        if msg.viewport is not None:
            self.vp = msg.viewport
        self.acc = PRESETS[msg.accuracy or self.default_accuracy]
        self.scene = msg.scene or msg.preset
        self._build(params, paused=msg.paused)

    def _on_view(self, msg: M.SetView) -> bool:
        self.vp = Viewport(**msg.model_dump(exclude={"type"}))
        self.lab = LabWindow()
        self._force_frame = True
        return False  # no ack: the next frame answers

    def _on_ping(self, msg: M.Ping) -> bool:
        self._send(M.Ack(of="ping", state=self.state))
        return False

    def _on_set_eps0(self, msg: M.SetEps0) -> None:
        self._check_eps0(self.p, msg.eps0)
        self._end_segment()
        self.p = self.p.with_(eps0=msg.eps0)
        rescale_strain(self.sim.state, msg.eps0)
        self.sim.p = self.p
        if self.ctl is not None:  # the bonds pushed over threshold break at the new speed's step
            self.ctl.expect(prior_speed(self.p))
        if self.state == "arrested":
            self.state = "running"
        self._new_segment()

    def _on_pause(self, msg: M.Pause) -> None:
        if self.state == "running":
            self.state = "paused"
        self.step_left = 0

    def _on_resume(self, msg: M.Resume) -> None:
        if self.state == "paused":
            self.state = "running"

    def _on_step(self, msg: M.Step) -> None:
        if self.state == "running":
            self.state = "paused"
        if self.state == "paused":
            self.step_left = msg.breaks
            self.step_deadline = self.clock() + STEP_TIMEOUT

    def _on_reset(self, msg: M.Reset) -> None:
        if self.scene and not math.isclose(self.p.eps0, load_preset(self.scene).params.eps0,
                                           rel_tol=1e-9):
            self.scene = None  # its eps0 moved: the run is no longer the preset
        self._build(self.p, paused=self.state == "paused")

    def _on_speed(self, msg: M.Speed) -> None:
        self.speed = msg.factor

    @staticmethod
    def _check_eps0(p: RunParams, eps0: float) -> None:
        if eps0 >= p.eps_c:
            raise ValueError(f"eps0={eps0:g} must be below eps_c={p.eps_c:g}: at eps_c every "
                             "crack-layer bond reaches threshold at once (V diverges)")

    def _build(self, p: RunParams, *, paused: bool) -> None:
        self._check_eps0(p, p.eps0)
        if self.sim is not None:
            self._end_segment()
        window = self.acc.window or Window()  # live runs are always windowed
        self.sim = Simulation(p, dt_frac=self.acc.dt_frac, dtype=self.acc.np_dtype,
                              window=window, effects=self.effects,
                              memory_budget=self.memory_budget)  # refused before allocating
        c = single_run_sites_per_step(self.acc)
        self.ctl = None if c is None else StepController(
            self.sim, c, dt_frac=self.acc.dt_frac, prior_V=prior_speed(p))
        self.p = p
        self.lab = LabWindow()
        self.state = "paused" if paused else "running"
        self.step_left = 0
        self._breaks = []
        self._prev_tip = self.sim.tip_count
        self._chunk = 16
        self.off_line = OffLineBreaks(p)  # the lattice's damage outlives a change of eps0
        self._new_segment()
        self._force_frame = True
        self._last_profile = self.clock()
        self.outbox.forget_latest()  # the old run's stats, profile and frame must not follow
        self._send(M.Started(params=p.model_dump(), accuracy=self.acc.name, scene=self.scene,
                             derived=self._derived()))

    def _derived(self) -> dict[str, float]:
        p, sim = self.p, self.sim
        return {"k": p.k, "tau": p.tau, "V0": p.V0, "G0": p.G0, "G_over_G0": p.G_over_G0,
                "n": p.n, "crack_row": p.crack_row, "dt": sim.dt,
                "window_columns": sim.state.nc, "lower_bound": p.lower_bound_G_over_G0(),
                "relaxation_time": p.relaxation_time, "lattice_speed": p.lattice_speed,
                "frame_rate": self.frame_rate}

    # -- segments: one eps0 held steady, one V-G point ------------------------
    def _new_segment(self) -> None:
        self.segments += 1
        self.segment = Segment(self.segments, self.p, self.sim.t, self.sim.x_tip,
                               self.acc.steady_tol)
        self.stall_after = stall_time(self.p, prior_speed(self.p))
        self._last_fit = 0.0

    def _end_segment(self) -> None:
        if self.segment.steady or self.state == "arrested":
            self.segment.refit()
            self._point(final=True)

    def _point(self, *, final: bool) -> None:
        point = self.segment.point(arrested=self.state == "arrested", final=final)
        if point is not None:
            s = point.V * self.sim.dt / self.p.d
            point = point.model_copy(update={"sites_per_step": s,
                                             "step_limited": is_step_limited(s, self.acc)})
            self._send(point)
            self.points += 1
