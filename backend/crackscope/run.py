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

from . import jsonsafe
from .accuracy import Accuracy, get_accuracy
from .footprint import check_memory, check_numbers
from .observers.tip import SpeedFit, fallback_speed, fit_block, ligament_jumps
from .params import RunParams
from .stepcontrol import StepController, prior_speed
from .steperror import (MAX_REFINE, dtype_for_bound, extrapolate_pair, judge_single_run,
                        single_run_sites_per_step, stall_time, step_error_per_site,
                        window_for_bound)
from .starts import check_start, steady_speed
from .stepper import Effects, Simulation, reduced_stable_step
from .trackers import (ARREST_RELAXATION_TIMES, MAX_PATH_L, Budget, EventLog,  # noqa: F401
                       FollowStep, NonFinite, PathEnd, Progress, SteadyFit, Stop, TipLooks,
                       TipStops, V_MIN_D_OVER_L)

STOP_REASONS = ("completed", "steady", "arrested", "shattered", "instant", "non_finite",
                "limit")

#: Below this tip advance per step (V dt / d, in sites) the dt extrapolation is skipped.
SLOW_SITES_PER_STEP = 0.005
#: A single run in place of the pair may take its step up to this fraction of the stable one.
SINGLE_DT_FRAC = 0.9
#: ... and its controller lets the tip advance this much more per step than planned.
SINGLE_MARGIN = 1.25
#: Work between two looks from Python (~50 ms of compiled stepping): each call of the
#: compiled loop first marks the lattice's clean columns, a third of a sweep.
CHUNK_BEAD_UPDATES = 1e8
#: The default budget of simulated time: the slowest running crack the model allows
#: moves V_MIN_D_OVER_L (d/L) V0 (the slowest steady crack measured, just above the
#: lower bound at L/d = 40, moves 0.35 (d/L) V0), and a run gets BUDGET_TRANSIENT strip
#: relaxation times plus the time to cover BUDGET_PATH_L strip heights (a windowed run)
#: or the strip (the full strip) at that speed; past it the run stops with ``limit``.
BUDGET_TRANSIENT = 4.0
BUDGET_PATH_L = 2.0
MOVING = ("steady", "completed", "limit")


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
    dt_pair: tuple[float, float] | None = None  # the steps of V_dt
    breaks_off_line: int = 0     # bonds broken off the crack line
    ligament_bonds: int = 0      # intact crack-layer bonds the tip passed (a ligament)
    sites_per_step: float = math.nan  # V dt/d of the (finest) run V was measured with
    step_bound: float = math.nan      # estimated relative error of V from the step
    step_limited: bool = False        # the step may still set V beyond the preset's bound
    dt_changes: int = 0               # how often the step followed the crack
    start: str = "homogeneous"        # the initial state (starts.py)
    history: tuple[np.ndarray, np.ndarray] | None = field(default=None, repr=False)
    stat_err: float = field(default=math.nan, repr=False)  # V_err without the step's share
    #: with ``profile=True``: wall seconds of the run, of the compiled loop, of
    #: its accepted sweeps and of its steps with a break (``Simulation.profile``),
    #: the bead-updates of its steps and the threads it ran on
    profile: dict | None = field(default=None, repr=False)

    def to_dict(self) -> dict:
        out = asdict(self)
        out.pop("history")
        out.pop("stat_err")
        if out["profile"] is None:
            out.pop("profile")
        return jsonsafe.encode(out)


def default_time_budget(p: RunParams, windowed: bool) -> float:
    """Simulated time a run of ``p`` may take by default (see V_MIN_D_OVER_L)."""
    n = p.n
    path_sites = BUDGET_PATH_L * n if windowed else p.columns - p.crack_cols
    reduced_time = BUDGET_TRANSIENT * n**2 + path_sites * n / V_MIN_D_OVER_L
    return reduced_time * p.eta / p.k


def preflight(p: RunParams, accuracy: str | Accuracy = "standard", *,
              effects: Effects = Effects(), memory_budget: float | None = None,
              start: str | None = None) -> dict:
    """Refuse (RunRefused) a point before it allocates: its numbers in the accuracy's
    dtype at the finest step it may take, and its memory estimate (returned) from
    ``start`` (default: the accuracy's), with a window at least as wide as ``run_point``
    gives it near the lower bound (``steperror.window_for_bound``)."""
    acc = get_accuracy(accuracy) if isinstance(accuracy, str) else accuracy
    if start is not None:
        acc = acc.with_(start=check_start(start))
    # at least the window and the dtype run_point chooses for the bound (no solver here)
    acc = dtype_for_bound(p, window_for_bound(p, acc, estimate=True))
    return _check_fits(p, acc, effects, memory_budget)


def _check_fits(p: RunParams, acc: Accuracy, effects: Effects, memory_budget) -> dict:
    finest = acc.dt_frac / (2 ** (MAX_REFINE + 1) if acc.extrapolate else 1)
    check_numbers(p, acc.np_dtype, finest * reduced_stable_step(p, effects.mass))
    return check_memory(p, dtype=acc.np_dtype, effects=effects, window=acc.window,
                        budget=memory_budget, start=acc.start)


def run_point(p: RunParams, accuracy: str | Accuracy = "standard", *,
              dt_frac: float | None = None, effects: Effects = Effects(),
              until_steady: float | None = None, full_strip: bool = False,
              max_sim_time: float = math.inf, max_tip: int | None = None,
              progress: Callable[[float], None] | None = None,
              cancel: Callable[[], bool] | None = None,
              keep_history: bool = False, memory_budget: float | None = None,
              profile: bool = False, start: str | None = None,
              pick_threads: bool = True) -> RunResult:
    """Run one point to a stop reason; see STOP_REASONS.  Each run stops with ``limit``
    after ``max_sim_time`` (default: ``default_time_budget``); a run over
    ``memory_budget`` bytes (default: ``footprint.default_memory_budget()``) is refused
    with RunRefused before it allocates.  ``start`` is the initial state (starts.py):
    by default the preset's, or the paper's homogeneous start with ``keep_history`` or a
    bead mass.  ``pick_threads``: the kernels' thread count is measured while the run
    goes (``threads.ThreadPicker``; False: numba's count)."""
    acc = get_accuracy(accuracy) if isinstance(accuracy, str) else accuracy
    if start is not None:
        acc = acc.with_(start=check_start(start))
    elif keep_history or effects.mass > 0:
        # a history shown is the paper's protocol; with inertia the steady crack is not
        # the overdamped travelling wave
        acc = acc.with_(start="homogeneous")
    if dt_frac is not None:  # the ceiling of the step (the step itself for a fixed step)
        acc = acc.with_(dt_frac=dt_frac)
    if until_steady is not None:
        acc = acc.with_(steady_tol=until_steady)
    if full_strip:
        acc = acc.with_(window=None)
    acc = _fit_to_bound(p, acc)
    _check_fits(p, acc, effects, memory_budget)
    kw = dict(effects=effects, max_sim_time=max_sim_time, max_tip=max_tip, cancel=cancel,
              keep_history=keep_history, memory_budget=memory_budget, profile=profile,
              pick_threads=pick_threads)
    if not acc.extrapolate:
        return _run_once(p, acc, progress=progress, **kw)
    # a step ceiling given explicitly is kept: no single run at a larger step
    return _run_extrapolated(p, acc, progress=progress, single_ok=dt_frac is None, **kw)


def _fit_to_bound(p: RunParams, acc: Accuracy) -> Accuracy:
    """The window, dtype and (for one run) the tip advance per step that the accuracy's
    stated bound needs at this point (``steperror``: near a thin strip's lower bound and
    near eps_c the preset's own may not meet it)."""
    acc = dtype_for_bound(p, window_for_bound(p, acc))
    if not acc.extrapolate and acc.sites_per_step is not None:
        acc = acc.with_(sites_per_step=single_run_sites_per_step(acc, step_error_per_site(p)))
    return acc


def _run_extrapolated(p: RunParams, acc: Accuracy, *, progress, single_ok: bool = True,
                      **kw) -> RunResult:
    """Richardson in dt: V* = V_f + (V_f - V_c)/(r - 1) from runs at dt and dt/r.

    Forward Euler's first-order error in V cancels; the pair is used only when
    it is in the asymptotic regime (``steperror.pair_in_asymptotic_regime``),
    and it is refined (both runs' ceilings halved) until its estimated residual
    meets the preset's bound or MAX_REFINE refinements are spent."""
    part = (lambda a, b: (lambda f: progress(a + b * f))) if progress else (lambda a, b: None)
    single = acc.with_(extrapolate=False)
    alone = _single_in_place_of_pair(p, acc) if single_ok else None
    if alone is not None:
        r = _run_once(p, alone, progress=progress, **kw)
        r.accuracy = acc.name
        if r.stop_reason in MOVING:
            r.message = _join(r.message, f"one run at <= {alone.sites_per_step:g} sites per step "
                              "(step error <= half the bound) costs fewer steps than the pair "
                              "for this slow crack")
        return r
    coarse = _run_once(p, single, progress=part(0.0, 1 / 3), **kw)
    if coarse.stop_reason not in MOVING:
        # arrest is decided by the static tip field, which does not depend on dt
        coarse.accuracy = acc.name
        return coarse
    if coarse.sites_per_step < SLOW_SITES_PER_STEP and coarse.step_bound <= acc.V_bound / 2:
        coarse.accuracy = acc.name
        coarse.message = _join(coarse.message, "not extrapolated: the step error "
                               f"({coarse.step_bound:.2%}) is below the bound for this slow crack")
        return coarse
    steps, wall, prof = coarse.steps, coarse.wall_s, coarse.profile
    for level in range(1, MAX_REFINE + 2):
        fine_acc = single.with_(dt_frac=acc.dt_frac / 2**level,
                                sites_per_step=_halved(acc.sites_per_step, level))
        share = 2 / 3 if level == 1 else 0.0
        fine = _run_once(p, fine_acc, ceiling_dt=coarse.dt / 2,
                         progress=part(1 / 3, share) if share else None, **kw)
        steps, wall = steps + fine.steps, wall + fine.wall_s
        if prof is not None:
            prof = {k: v + fine.profile[k] for k, v in prof.items() if k != "threads"}
            prof["threads"] = fine.profile["threads"]
        fine.accuracy = acc.name
        if not (fine.stop_reason in MOVING and math.isfinite(fine.V)
                and math.isfinite(coarse.V)):
            fine.message = _join(fine.message, f"not extrapolated: the finer run ended "
                                 f"{fine.stop_reason}")
            break
        pair = extrapolate_pair(coarse, fine)
        if pair.asymptotic and pair.bound <= acc.V_bound or level > MAX_REFINE:
            fine = _with_pair(fine, coarse, pair, acc)
            break
        coarse = fine
    fine.steps, fine.wall_s, fine.profile = steps, wall, prof
    if progress is not None:
        progress(1.0)
    return fine


def _single_in_place_of_pair(p: RunParams, acc: Accuracy) -> Accuracy | None:
    """One run instead of the Richardson pair where the crack's speed is known beforehand
    (the steady start) and one run whose step error C V dt/d (``step_error_per_site``) is
    at most half the bound takes fewer steps than the pair's two runs (3 steps of the
    coarse one per coarse step); None otherwise."""
    if acc.start != "steady" or acc.sites_per_step is None or not math.isfinite(acc.V_bound):
        return None
    if p.eps0 >= p.eps_c:
        return None  # "instant": no run at all
    V = steady_speed(p)[1]
    if not 0 < V < math.inf:
        return None
    stable = reduced_stable_step(p) * p.eta / p.k
    per_site = step_error_per_site(p)
    dt_single = min(SINGLE_DT_FRAC * stable, 0.5 * acc.V_bound * p.d / (per_site * V))
    dt_coarse = min(acc.dt_frac * stable, acc.sites_per_step * p.d / V)
    if 1.0 / dt_single > 3.0 / dt_coarse:
        return None
    # the ceiling is the step itself (rung 0); the controller's limit leaves room for a V
    # measured a little above the solver's before it halves the step
    return acc.with_(extrapolate=False, dt_frac=dt_single / stable,
                     sites_per_step=SINGLE_MARGIN * 0.5 * acc.V_bound / per_site)


def _halved(c: float | None, level: int) -> float | None:
    return None if c is None else c / 2**level


def _with_pair(fine: RunResult, coarse: RunResult, pair, acc: Accuracy) -> RunResult:
    fine.V_dt, fine.dt_pair = (coarse.V, fine.V), (coarse.dt, fine.dt)
    fine.dt = coarse.dt  # the pair is named by its coarse step
    stat = math.hypot(pair.stat_weight_fine * fine.stat_err, pair.stat_weight_coarse
                      * coarse.stat_err)
    if pair.asymptotic:
        fine.V = pair.V
        fine.step_bound = pair.bound
    else:
        fine.step_bound = max(fine.step_bound, pair.correction)
        fine.message = _join(fine.message, "not extrapolated: the pair (dt, dt/"
                             f"{pair.ratio:g}) is not in the asymptotic regime "
                             f"(V ratio {coarse.V / fine.V:.4f})")
        stat = fine.stat_err
    fine.step_limited = (not pair.asymptotic) or fine.step_bound > acc.V_bound
    fine.V_err = math.hypot(stat, fine.step_bound * fine.V)
    fine.V_over_V0 = fine.V / fine.V0
    return fine


def _join(a: str, b: str) -> str:
    return f"{a}; {b}" if a else b


def _run_once(p: RunParams, acc: Accuracy, *, effects: Effects, max_sim_time: float,
              max_tip: int | None, progress, cancel, keep_history: bool,
              memory_budget: float | None = None, ceiling_dt: float | None = None,
              profile: bool = False, pick_threads: bool = True) -> RunResult:
    t0 = time.perf_counter()
    base = dict(params=p.model_dump(), accuracy=acc.name, start=acc.start, G=p.G, G0=p.G0, V0=p.V0,
                G_over_G0=p.G_over_G0)
    if p.eps0 >= p.eps_c:
        return RunResult(**base, stop_reason="instant", V=math.inf, V_err=0.0,
                         V_over_V0=math.inf, steps=0, breaks_stretch=0, breaks_shear=0,
                         sim_time=0.0, wall_s=time.perf_counter() - t0, dt=0.0,
                         message="eps0 >= eps_c: the whole crack layer is at threshold at once")
    sim = Simulation(p, dt_frac=acc.dt_frac, dtype=acc.np_dtype, effects=effects,
                     window=acc.window, memory_budget=memory_budget, start=acc.start,
                     pick_threads=pick_threads)
    log, tip_stops, steady, ctl, trackers = _trackers(sim, acc, ceiling_dt, max_tip)
    trackers.append(_budget(p, acc.window is not None, max_sim_time, cancel))
    if progress is not None:
        trackers.append(Progress(progress, lambda s: _progress(s, p, acc.window is not None)))
    if sim.in_equilibrium():
        stop = Stop("arrested", "the relaxed start is in equilibrium with no bond at threshold")
    else:
        # chunks sized by work, down to one step, so a cancel lands within ~0.2 s at any size
        stop = sim.run(trackers, chunk_steps=max(1, int(CHUNK_BEAD_UPDATES / sim.beads)))
    if stop.reason == "cancelled":
        raise Cancelled()
    V, V_err, fit, message = _final_speed(stop, steady)
    if progress is not None:
        progress(1.0)
    ev = log.events()
    s, h = sim.breaks
    _, first, broke = ligament_jumps(ev, p.crack_cols, p.crack_row)
    wall = time.perf_counter() - t0
    r = RunResult(**base, stop_reason=stop.reason, V=V, V_err=V_err, V_over_V0=V / p.V0,
                  steps=sim.steps, breaks_stretch=s, breaks_shear=h, sim_time=sim.t,
                  wall_s=wall, dt=sim.dt, t_steady=fit.t_steady,
                  x_final=sim.x_tip, message=message, breaks_off_line=tip_stops.off_line.count,
                  ligament_bonds=int(np.sum(broke - first)),
                  dt_changes=ctl.changes if ctl is not None else 0,
                  history=steady.history(since_step=False) if keep_history else None)
    r.stat_err = V_err
    if profile:
        r.profile = {"wall_s": wall, "bead_updates": float(sim.steps * sim.beads),
                     "threads": sim.threads, **sim.profile()}
    judge_single_run(r, acc, at_floor=ctl is not None and ctl.at_floor)
    return r


def _trackers(sim: Simulation, acc: Accuracy, ceiling_dt: float | None, max_tip: int | None):
    """The stop rules of one run, in the order they are asked (before the budget)."""
    p, sf, windowed = sim.p, sim.start_field, acc.window is not None
    prior = sf.V if sf is not None and sf.V > 0 else prior_speed(p)
    log = EventLog()
    block = fit_block(p, acc.steady_block_L if acc.start == "steady" else None)
    # leave out the far-edge zone of a full strip
    steady = SteadyFit(p, log, block=block, tol=acc.steady_tol,
                       x_max=math.inf if windowed else p.W - p.L)
    tip_stops = TipStops(p, stall_after=stall_time(p, prior))
    trackers = [log, NonFinite(), PathEnd(p, windowed=windowed, max_tip=max_tip), tip_stops,
                TipLooks(0.5 * block / p.d)]  # sites between two looks
    ctl = None
    if acc.sites_per_step is not None:
        ceiling = None if ceiling_dt is None else ceiling_dt * p.k / p.eta
        ctl = StepController(sim, acc.sites_per_step, dt_frac=acc.dt_frac,
                             ceiling_hc=ceiling, prior_V=prior)
        trackers.append(FollowStep(ctl, [steady.restart]))
    return log, tip_stops, steady, ctl, trackers + [steady]


def _budget(p: RunParams, windowed: bool, max_sim_time: float, cancel) -> Budget:
    if math.isfinite(max_sim_time):
        return Budget(sim_time=max_sim_time, cancel=cancel)
    t_end = default_time_budget(p, windowed)
    return Budget(sim_time=t_end, cancel=cancel, message=(
        f"stopped at the default budget of simulated time, {t_end:.4g} (the slowest crack "
        f"the model allows, {V_MIN_D_OVER_L:g} (d/L) V0, over {BUDGET_PATH_L:g} L of path "
        "or the strip)"))


def _final_speed(stop: Stop, steady: SteadyFit) -> tuple[float, float, SpeedFit, str]:
    """V, its error, the fit it came from and the run's message, for the stop."""
    fit, message = steady.fit, stop.message
    if stop.reason == "arrested":
        return 0.0, 0.0, fit, message
    if stop.reason in ("non_finite", "shattered"):
        return math.nan, math.nan, fit, message
    if stop.reason != "steady":
        fit = steady.refit()
        if fit.blocks == 0 and steady.fit_from > 0:
            fit = steady.refit(since_step=False)
            message = _join(message, "V fitted across a change of step")
    if fit.blocks == 0:
        fit = fallback_speed(*steady.history(since_step=False))
        message = _join(message, "no steady state detected: V from the second half of the path")
    return fit.V, fit.V_err, fit, message


def _progress(sim: Simulation, p: RunParams, windowed: bool) -> float:
    """Fraction done: of the strip, or of a typical path to a steady fit."""
    span = p.columns - p.crack_cols if not windowed else 24 * fit_block(p) / p.d
    return min(0.99, max(0.0, (sim.tip_count - p.crack_cols) / max(1.0, span)))
