"""The reproduction's tasks: plain functions of a JSON payload returning JSON.

Each is run through :class:`~crackscope.reproduce.cache.TaskPool` and stored
(``reproduce_results``).  ``params`` in a payload is a RunParams dict.
"""

from __future__ import annotations

import math

import numpy as np

from ..params import RunParams


def _acc(payload: dict):
    from ..accuracy import get_accuracy
    from ..stepper import Window

    acc = get_accuracy(payload.get("accuracy", "standard"))
    ch = {}
    if "dt_frac" in payload:
        ch["dt_frac"] = payload["dt_frac"]
    if "window" in payload:
        ch["window"] = Window(*payload["window"])
    if "steady_tol" in payload:
        ch["steady_tol"] = payload["steady_tol"]
    if "dtype" in payload:
        ch["dtype"] = payload["dtype"]
    if "extrapolate" in payload:
        ch["extrapolate"] = bool(payload["extrapolate"])
    if "start" in payload:
        ch["start"] = payload["start"]
    return acc.with_(**ch) if ch else acc


def _thin(t: np.ndarray, x: np.ndarray, n: int = 400):
    if len(t) <= n:
        return t.tolist(), x.tolist()
    idx = np.unique(np.linspace(0, len(t) - 1, n).astype(int))
    return t[idx].tolist(), x[idx].tolist()


def trace(payload: dict) -> dict:
    """x_tip(t) and the block speeds V(t) of one time-stepped run (Fig. 1b)."""
    from ..observers.tip import block_speeds, fit_block
    from ..run import run_point
    from ..stepper import Effects

    p = RunParams(**payload["params"])
    eff = Effects(mass=payload.get("mass", 0.0))
    r = run_point(p, _acc(payload), effects=eff, keep_history=True)
    t, x = r.history
    v, tb, _ = block_speeds(t, x, fit_block(p))
    tt, xx = _thin(t, x)
    out = r.to_dict()
    out.update(t=tt, x=xx, block_t=tb.tolist(), block_V=v.tolist())
    return out


def point(payload: dict) -> dict:
    """One time-stepped V point with a custom accuracy or effects (no history)."""
    from ..run import run_point
    from ..stepper import Effects

    p = RunParams(**payload["params"])
    eff = Effects(mass=payload.get("mass", 0.0))
    return run_point(p, _acc(payload), effects=eff).to_dict()


def probe(payload: dict) -> dict:
    """Arrested or propagating? The crack is run until it has advanced ``advance``
    sites (propagating) or stayed put for one strip relaxation time (arrested)."""
    from ..run import run_point

    p = RunParams(**payload["params"])
    adv = int(payload["advance"])
    # the paper's protocol decides arrest: from homogeneous strain, not from a start that
    # is the static equilibrium below the lower bound
    r = run_point(p, _acc({"start": "homogeneous", **payload}), max_tip=p.crack_cols + adv)
    return {"eps0": p.eps0, "G_over_G0": p.G_over_G0, "stop_reason": r.stop_reason,
            "propagates": r.stop_reason != "arrested",
            "advanced": (r.x_final / p.d - p.crack_cols) if math.isfinite(r.x_final) else None,
            "sim_time": r.sim_time, "wall_s": r.wall_s}


def shape(payload: dict) -> dict:
    """Crack-tip opening just before and after a tip break (Fig. 2)."""
    from ..observers.shape import tip_shape_run

    p = RunParams(**payload["params"])
    acc = _acc(payload)
    return tip_shape_run(p, acc, advance=int(payload["advance"]),
                         span=int(payload.get("span", 40)),
                         after_frac=float(payload.get("after_frac", 0.25))).to_dict()


def static(payload: dict) -> dict:
    """sigma_M/sigma0 of the finite lattice (sparse equilibrium)."""
    from ..static import static_tip_stress

    r = static_tip_stress(RunParams(**payload["params"]))
    return {"L_over_d": r.L_over_d, "sigma_M_over_sigma0": r.sigma_M_over_sigma0, "k2": r.k2,
            "wall_s": r.wall_s}


def exact_static(payload: dict) -> dict:
    """The exact semi-infinite tip stress at L/d = n."""
    from ..static import semi_infinite_tip_strain

    n = int(payload["n"])
    S = semi_infinite_tip_strain(n)
    return {"L_over_d": n, "sigma_M_over_sigma0": S, "k2": S / math.sqrt(n),
            "k1": n / S**2}


def steady_curve(payload: dict) -> dict:
    """G/G0 at the reduced speeds c = V eta/(k d) (exact solver), at L/d = n."""
    from ..steady import tip_strain_wh

    n = int(payload["n"])
    cs = [float(c) for c in payload["c"]]
    G = [tip_strain_wh(c, n) ** -2 for c in cs]
    return {"L_over_d": n, "c": cs, "G_over_G0": G}


def exponent(payload: dict) -> dict:
    """nu at L/d = n by the paper's rule and over all points (scaling.exponent)."""
    from ..scaling import exponent as nu

    return nu(int(payload["n"]), int(payload.get("points", 7)),
              float(payload.get("lo_factor", 3.0)), float(payload.get("hi", 0.5)))


def slope_at_0(payload: dict) -> dict:
    """(G/G0)/c at small c = V eta/(k d), far inside a wide strip (L/d = n, c n >= 100)."""
    from ..steady import tip_strain_wh

    n = int(payload["n"])
    cs = [float(c) for c in payload["c"]]
    return {"L_over_d": n, "c": cs, "G_over_G0_over_c": [tip_strain_wh(c, n) ** -2 / c for c in cs]}


def steady_G(payload: dict) -> dict:
    """V/V0 (exact) at the G/G0 values, at L/d = n (d = 1 units, c = V eta/(k d))."""
    from ..steady import steady_for_G

    n = int(payload["n"])
    return {"L_over_d": n, "G_over_G0": payload["G"],
            "c": [steady_for_G(n, float(x)).c for x in payload["G"]]}
