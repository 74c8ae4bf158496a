"""Crack-tip opening profile just before and just after a tip break (Fig. 2a).

The opening along the crack layer is ``u(i, m+1) - u(i, m)`` (docs/physics.md).

* **before**: the state at the break instant of the tip bond: the compiled loop
  splits the step there and stops (``Simulation.advance(stop_on_tip=True)``);
  the state at that instant is the step's interpolated start buffer
  (``buf[ist[PREV]]``), before the rest of the step is taken.
* **after**: the state a short time ``after_frac x T`` later, ``T`` the mean
  interval between the ``breaks`` tip-moving breaks before it (the local period);
  default ``after_frac = 0.25``, so the new tip bond has made a quarter of its
  way to threshold.  (Right *at* the break the displacements are those of
  "before"; only the broken bond differs.)

Profiles are given on columns ``i - i_b`` (``i_b`` the bond that just broke, so
``0`` is the broken tip bond and ``1`` the new tip) and in units of ``eps_c d``:
a value 1 at ``0`` in "before" is the threshold.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np

from .. import kernels as K
from ..params import RunParams
from ..stepcontrol import StepController, prior_speed
from ..stepper import Simulation
from ..trackers import FollowStep, NonFinite, PathEnd, TipLooks


@dataclass
class TipShape:
    eps0: float
    L_over_d: int
    columns: list          # i - i_b
    before: list           # opening / (eps_c d) at the break instant
    after: list            # ... after_frac * T later
    t_break: float
    t_after: float
    period: float          # T: mean interval between the previous tip-moving breaks
    V_local: float         # tip advance / time over those breaks
    tip_column: int        # i_b (global)
    after_frac: float

    def to_dict(self) -> dict:
        return asdict(self)


def layer_opening(sim, buf_index: int | None = None) -> tuple[int, np.ndarray]:
    """(global column of the first, opening / (eps_c d)) along the whole crack layer,
    of the current displacements or of buffer ``buf_index``."""
    s, p = sim.state, sim.p
    u = s.u if buf_index is None else s.buf[buf_index, 1:-1, :]
    m = p.crack_row
    return s.col_offset, (u[:, m + 1] - u[:, m]).astype(np.float64) / (p.eps_c * p.d)


def _opening(sim, buf_index: int, cols: np.ndarray) -> np.ndarray:
    col0, op = layer_opening(sim, buf_index)
    local = cols - col0
    ok = (local >= 0) & (local < len(op))
    out = np.full(len(cols), np.nan)
    out[ok] = op[local[ok]]
    return out


def _next_tip_break(sim) -> float:
    """Advance to the next break that moves the tip; its time (nan if none)."""
    n0 = len(sim.events())
    while True:
        code = sim.advance(stop_on_tip=True, max_steps=2_000_000)
        ev = sim.events()
        if code == K.STOP_TIP_BREAK:
            return float(ev[-1, K.EV_T])
        if code in (K.STOP_NONFINITE, K.STOP_STEPS) or (code == K.STOP_TIP and sim.completed):
            return math.nan
        if len(ev) == n0 and code != K.STOP_TIP:
            return math.nan


def capture(sim, *, span: int = 40, after_frac: float = 0.25, breaks: int = 6) -> TipShape:
    """From the running ``sim``: time ``breaks`` tip-moving breaks, then capture the next."""
    times, tips = [], []
    for _ in range(breaks + 1):
        times.append(_next_tip_break(sim))
        tips.append(sim.tip_count)
    if not all(map(math.isfinite, times)):
        raise RuntimeError("the crack stopped before the tip shape could be captured")
    T = (times[-1] - times[0]) / breaks
    V = (tips[-1] - tips[0]) * sim.p.d / (times[-1] - times[0])
    t3 = times[-1]
    ib = sim.tip_count - 1
    cols = np.arange(ib - span, ib + span + 1)
    before = _opening(sim, int(sim.state.ist[K.PREV]), cols)
    t_after = t3 + after_frac * T
    sim.advance(t_stop=t_after, stop_on_tip=True)
    after = _opening(sim, int(sim.state.ist[K.CUR]), cols)
    return TipShape(eps0=sim.p.eps0, L_over_d=sim.p.n, columns=(cols - ib).tolist(),
                    before=before.tolist(), after=after.tolist(), t_break=t3,
                    t_after=sim.t, period=T, V_local=V, tip_column=int(ib),
                    after_frac=after_frac)


def tip_shape_run(p: RunParams, acc, *, advance: int, span: int = 40,
                  after_frac: float = 0.25) -> TipShape:
    """Run ``p`` until the crack has advanced ``advance`` sites, then capture.

    The step follows the crack as in ``run_point`` (a fast crack at a fixed step
    would be captured at one site per step, its tip field that of the step)."""
    sim = Simulation(p, dt_frac=acc.dt_frac, dtype=acc.np_dtype, window=acc.window)
    ctl = None
    if acc.sites_per_step is not None:
        ctl = StepController(sim, acc.sites_per_step, dt_frac=acc.dt_frac,
                             prior_V=prior_speed(p))
    trackers = [NonFinite(), PathEnd(p, windowed=acc.window is not None,
                                     max_tip=p.crack_cols + advance)]
    if ctl is not None:
        trackers += [TipLooks(4), FollowStep(ctl)]
    if sim.run(trackers, chunk_steps=1 << 62).reason == "non_finite":
        raise RuntimeError("non-finite displacement")
    return capture(sim, span=span, after_frac=after_frac)


def live_profile(sim, V: float | None, *, budget_s: float = 0.05, t_stop: float = math.inf,
                 clock=time.perf_counter):
    """For the live view: (columns relative to the bond that broke, opening before,
    opening after) around the next tip break, or None when it does not come within
    ``budget_s`` of ``clock`` or before the simulated time ``t_stop``.

    'Before' is at most an eighth of the time between tip breaks (``d / V``) ahead
    of the break, 'after' the same time after it.  The caller drains the events."""
    p = sim.p
    per_break = (p.d / V / sim.dt) if V else 400.0
    k = int(min(max(per_break / 8.0, 1), 4000))
    deadline = clock() + budget_s
    before = layer_opening(sim)
    while True:
        code = sim.advance(max_steps=k, t_stop=t_stop, stop_on_tip=True)
        if code == K.STOP_TIP_BREAK:
            break
        if code in (K.STOP_NONFINITE, K.STOP_TIME) or clock() > deadline:
            return None
        before = layer_opening(sim)
    ref = sim.tip_count - 1  # global column of the bond that just broke
    sim.advance(max_steps=k)
    after = layer_opening(sim)
    lo = max(before[0], after[0], ref - max(8, p.n // 3))
    hi = min(before[0] + len(before[1]), after[0] + len(after[1]), ref + max(4, p.n // 8))
    if hi - lo < 2:
        return None
    cols = np.arange(lo, hi, max(1, (hi - lo) // 400))
    return cols - ref, before[1][cols - before[0]], after[1][cols - after[0]]
