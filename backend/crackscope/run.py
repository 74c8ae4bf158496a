"""One V–G point: run a Simulation to a stop reason and fit the steady speed.

``run_point`` is what the CLI, the sweep jobs and the reproduction call.  It
knows nothing of web or jobs: progress and cancellation come in as callbacks.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from typing import Callable

import numpy as np

from . import kernels as K
from .accuracy import Accuracy, get_accuracy
from .observers.tip import NO_FIT, SpeedFit, fallback_speed, fit_speed, tip_history
from .params import RunParams
from .stepper import Effects, Simulation

STOP_REASONS = ("completed", "steady", "arrested", "instant", "non_finite", "limit")

#: A run is arrested after this many strip relaxation times (L/d)^2 eta/k
#: without a break: about ten times the slowest mode's time constant.
ARREST_RELAXATION_TIMES = 1.0
#: Below this tip advance per step (V dt / d, in sites) the dt extrapolation is skipped.
SLOW_SITES_PER_STEP = 0.01
#: Work between two looks from Python (~10 ms of compiled stepping).
CHUNK_BEAD_UPDATES = 2e7
#: Blocks of the tip path used to fit V, in units of L (at least 4 sites).
BLOCK_L = 0.125


class Cancelled(Exception):
    """Raised inside run_point when the cancel callback says so."""


@dataclass
class RunResult:
    params: dict
    accuracy: str
    stop_reason: str
    V: float
    V_err: float
    G: float
    G0: float
    V0: float
    G_over_G0: float
    V_over_V0: float
    steps: int
    breaks_stretch: int
    breaks_shear: int
    sim_time: float
    wall_s: float
    dt: float
    t_steady: float = math.nan
    x_final: float = math.nan
    message: str = ""
    V_dt: tuple[float, float] | None = None  # (V at dt, V at dt/2) when extrapolated
    history: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)
    #: with ``profile=True``: wall seconds of the run, of the compiled loop, of
    #: its accepted sweeps and of its steps with a break (``Simulation.profile``),
    #: and the bead-updates of its steps
    profile: dict | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        out = asdict(self)
        out.pop("history")
        if out["profile"] is None:
            out.pop("profile")
        return {k: _json_number(v) for k, v in out.items()}


def _json_number(v):
    """Strict-JSON form: NaN becomes null, an infinite speed the string "inf"."""
    if isinstance(v, float) and not math.isfinite(v):
        return None if math.isnan(v) else ("inf" if v > 0 else "-inf")
    return v


def _block(p: RunParams) -> float:
    return max(4.0 * p.d, BLOCK_L * p.L)


def run_point(p: RunParams, accuracy: str | Accuracy = "standard", *,
              dt_frac: float | None = None, effects: Effects = Effects(),
              until_steady: float | None = None, full_strip: bool = False,
              max_sim_time: float = math.inf, max_tip: int | None = None,
              progress: Callable[[float], None] | None = None,
              cancel: Callable[[], bool] | None = None,
              keep_history: bool = False, profile: bool = False) -> RunResult:
    """Run one point to a stop reason; see STOP_REASONS."""
    acc = get_accuracy(accuracy) if isinstance(accuracy, str) else accuracy
    if dt_frac is not None:
        acc = acc.with_(dt_frac=dt_frac)
    if until_steady is not None:
        acc = acc.with_(steady_tol=until_steady)
    if full_strip:
        acc = acc.with_(window=None)
    kw = dict(effects=effects, max_sim_time=max_sim_time, max_tip=max_tip, cancel=cancel,
              keep_history=keep_history, profile=profile)
    if not acc.extrapolate:
        return _run_once(p, acc, progress=progress, **kw)
    return _run_extrapolated(p, acc, progress=progress, **kw)


def _run_extrapolated(p: RunParams, acc: Accuracy, *, progress, **kw) -> RunResult:
    """V* = 2 V(dt/2) - V(dt): forward Euler's first-order error in V cancels."""
    part = (lambda a, b: (lambda f: progress(a + b * f))) if progress else (lambda a, b: None)
    coarse = _run_once(p, acc.with_(extrapolate=False), progress=part(0.0, 1 / 3), **kw)
    moving = ("steady", "completed", "limit")
    if coarse.stop_reason not in moving:
        # arrest is decided by the static tip field, which does not depend on dt
        coarse.accuracy = acc.name
        return coarse
    if coarse.V * coarse.dt / p.d < SLOW_SITES_PER_STEP:
        # Euler's error in V is at most ~0.25 V dt/d (docs/accuracy.md): a slow crack
        # is already within ~0.25 % at this dt, and the finer run would double its cost.
        coarse.accuracy = acc.name
        coarse.V_err = math.hypot(coarse.V_err, 0.25 * coarse.V**2 * coarse.dt / p.d)
        coarse.message = "not extrapolated: dt error below 0.25 % for this slow crack"
        return coarse
    fine = _run_once(p, acc.with_(extrapolate=False, dt_frac=acc.dt_frac / 2),
                     progress=part(1 / 3, 2 / 3), **kw)
    fine.accuracy = acc.name
    fine.dt = coarse.dt  # the pair is (dt, dt/2)
    fine.steps += coarse.steps
    fine.wall_s += coarse.wall_s
    if fine.profile is not None:
        fine.profile = {k: v + coarse.profile[k] for k, v in fine.profile.items()}
    if not (coarse.stop_reason in moving and fine.stop_reason in moving
            and math.isfinite(coarse.V) and math.isfinite(fine.V)):
        fine.message = (fine.message + "; " if fine.message else "") + \
            f"not extrapolated: the dt run ended {coarse.stop_reason}"
        return fine
    fine.V_dt = (coarse.V, fine.V)
    fine.V = 2.0 * fine.V - coarse.V
    fine.V_err = math.hypot(2.0 * fine.V_err, coarse.V_err)
    fine.V_over_V0 = fine.V / p.V0
    return fine


def _run_once(p: RunParams, acc: Accuracy, *, effects: Effects, max_sim_time: float,
              max_tip: int | None, progress, cancel, keep_history: bool,
              profile: bool = False) -> RunResult:
    t0 = time.perf_counter()
    base = dict(params=p.model_dump(), accuracy=acc.name, G=p.G, G0=p.G0, V0=p.V0,
                G_over_G0=p.G_over_G0)
    if p.eps0 >= p.eps_c:
        return RunResult(**base, stop_reason="instant", V=math.inf, V_err=0.0,
                         V_over_V0=math.inf, steps=0, breaks_stretch=0, breaks_shear=0,
                         sim_time=0.0, wall_s=time.perf_counter() - t0, dt=0.0,
                         message="eps0 >= eps_c: the whole crack layer is at threshold at once")
    sim = Simulation(p, dt_frac=acc.dt_frac, dtype=acc.np_dtype, effects=effects,
                     window=acc.window)
    windowed = acc.window is not None
    x_max = math.inf if windowed else p.W - p.L  # leave out the far-edge zone
    chunk = max(64, int(CHUNK_BEAD_UPDATES / sim.state.buf[0].size))
    next_fit_tip = p.crack_cols + 8 * _block(p) / p.d
    arrest_after = ARREST_RELAXATION_TIMES * p.relaxation_time
    fit: SpeedFit = NO_FIT
    reason, message = "limit", ""
    t_last = 0.0
    end_tip = max_tip if max_tip is not None else (math.inf if windowed else p.columns)
    look_every = max(1, int(0.5 * _block(p) / p.d))  # sites between two looks
    while True:
        code = sim.advance(max_steps=chunk, tip_stop=int(min(end_tip, sim.tip_count + look_every)))
        ev = sim.events()
        if len(ev):
            t_last = float(ev[-1, K.EV_T])
        if code == K.STOP_NONFINITE:
            reason, message = "non_finite", f"non-finite displacement at t={sim.t:.6g}"
            break
        if sim.completed or sim.tip_count >= end_tip:
            reason = "completed" if sim.completed else "limit"
            break
        if sim.t - t_last > arrest_after:
            reason = "arrested"
            break
        if acc.steady_tol is not None and sim.tip_count >= next_fit_tip:
            next_fit_tip = sim.tip_count + 0.5 * _block(p) / p.d
            t, x = tip_history(ev, p.crack_cols, p.d)
            fit = fit_speed(t, x, block=_block(p), x_max=x_max)
            if _is_steady(fit, acc.steady_tol):
                reason = "steady"
                break
        if sim.t >= max_sim_time:
            break
        if progress is not None:
            progress(_progress(sim, p, windowed))
        if cancel is not None and cancel():
            raise Cancelled()
    ev = sim.events()
    t, x = tip_history(ev, p.crack_cols, p.d)
    if reason == "arrested":
        V, V_err = 0.0, 0.0
    elif reason == "non_finite":
        V, V_err = math.nan, math.nan
    else:
        if reason != "steady":
            fit = fit_speed(t, x, block=_block(p), x_max=x_max)
        if fit.blocks == 0:
            fit = fallback_speed(t, x)
            message = message or "no steady state detected: V from the second half of the path"
        V, V_err = fit.V, fit.V_err
    if progress is not None:
        progress(1.0)
    s, h = sim.breaks
    wall = time.perf_counter() - t0
    return RunResult(**base, stop_reason=reason, V=V, V_err=V_err, V_over_V0=V / p.V0,
                     steps=sim.steps, breaks_stretch=s, breaks_shear=h, sim_time=sim.t,
                     wall_s=wall, dt=sim.dt, t_steady=fit.t_steady,
                     x_final=sim.x_tip, message=message,
                     history=(t, x) if keep_history else None,
                     profile={"wall_s": wall, "bead_updates": float(sim.steps * sim.state.buf[0].size),
                              **sim.profile()} if profile else None)


def _is_steady(fit: SpeedFit, tol: float) -> bool:
    return (fit.blocks >= 8 and fit.rel_err < tol
            and abs(fit.drift) < 2.0 * tol + 4.0 * fit.rel_err)


def _progress(sim: Simulation, p: RunParams, windowed: bool) -> float:
    """Fraction done: of the strip, or of a typical path to a steady fit."""
    span = p.columns - p.crack_cols if not windowed else 24 * _block(p) / p.d
    return min(0.99, max(0.0, (sim.tip_count - p.crack_cols) / max(1.0, span)))
