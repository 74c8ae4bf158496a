"""Compiled kernels: the only module (with ``jit``) that knows about numba.

The lattice is stored column-major with one ghost column on each side:
``u[I, j]`` is bead column ``I - 1`` (``I = 1 .. nc``) and row ``j = 0 .. n``.

* ``ws[I, j]`` is 1 while the stretch bond (I, j)-(I, j+1) is intact (row n: 0).
* ``wh[I, j]`` is 1 while the shear bond (I-1, j)-(I, j) is intact; the ghost
  columns' bonds (``wh[1]`` and ``wh[nc + 1]``) are 0, which makes free edges.
* Rows 0 and n are the grips and are never written.

Three state buffers ``buf[0..2]`` rotate: *prev* (one step back), *cur* and a
scratch *next*.  Each sweep computes next from cur and, in the same pass, checks
every intact bond of cur against its threshold; a crossing rolls back to
*prev*, where the break instant is found by linear interpolation (exact for
forward Euler), the bond is removed and the rest of the step is taken from
there.  The stepping loop, the event handling and the bookkeeping all run in
compiled code; Python only sees the state between calls.

The effects a scene switches on are the boolean arguments ``SHEAR`` (shear
bonds may break), ``ALL`` (every bond may break, not just the crack layer),
``DIS`` (per-bond thresholds) and ``INERTIA`` (bead mass).  They are invariant
in every loop, so LLVM unswitches the loops and a switched-off effect costs no
work per bead (``benchmarks/bench_scene_overhead.py`` measures it).
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .jit import jit

# indices of the integer state vector ``ist``
CUR, PREV, TIP, NEV, NSTRETCH, NSHEAR = range(6)
# indices of the float state vector ``fst``
TIME, HPREV = range(2)
# stop codes returned by the advance loop
STOP_STEPS, STOP_EVENTS_FULL, STOP_TIP, STOP_NONFINITE, STOP_TIP_BREAK, STOP_TIME = range(6)
# event record columns
EV_T, EV_KIND, EV_COL, EV_ROW, EV_TIP = range(5)
EVENT_FIELDS = 5
NONFINITE_EVERY = 64
#: below this many beads a step runs on one thread
PARALLEL_MIN_BEADS = 40_000



@jit(inline="always")
def sweep_column(I, src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row, check,
                 SHEAR, ALL, DIS, INERTIA):
    """Step column I of src into dst; return how many of its bonds cross."""
    hc, h, mu, th = coef[0], coef[1], coef[2], coef[3]
    n = src.shape[1] - 1
    crossed = 0  # a count of booleans: the form LLVM vectorises best
    for j in range(1, n):
        uc = src[I, j]
        sp = ws[I, j] * (src[I, j + 1] - uc)
        sm = ws[I, j - 1] * (src[I, j - 1] - uc)
        hl = wh[I, j] * (src[I - 1, j] - uc)
        hr = wh[I + 1, j] * (src[I + 1, j] - uc)
        lap = sp + sm + hl + hr
        if INERTIA:
            v = (mu * vsrc[I, j] + hc * lap) / (mu + h)
            vdst[I, j] = v
            dst[I, j] = uc + h * v
        else:
            dst[I, j] = uc + hc * lap
        if ALL:
            ts = ths[I, j] if DIS else th
            crossed += sp >= ts
            if SHEAR:
                t = thh[I, j] if DIS else th
                crossed += (hl >= t) | (hl <= -t)
    if not check:
        return 0
    if ALL:
        e = ws[I, 0] * (src[I, 1] - src[I, 0])
        crossed += e >= (ths[I, 0] if DIS else th)
    else:
        crossed = 0
        e = ws[I, m_row] * (src[I, m_row + 1] - src[I, m_row])
        crossed += e >= (ths[I, m_row] if DIS else th)
    return crossed


@jit(parallel=True)
def sweep(src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row,
          check, flags, SHEAR, ALL, DIS, INERTIA):
    """dst = one step from src; flag the columns of src whose bonds cross.

    ``coef`` holds, in the state's dtype, (h k/eta, h, m/eta, threshold, 0):
    keeping them in that dtype keeps float32 runs in float32 arithmetic.
    Returns the number of flagged columns.
    """
    hits = 0
    for I in prange(1, src.shape[0] - 1):
        c = sweep_column(I, src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row, check,
                         SHEAR, ALL, DIS, INERTIA)
        if check:
            flags[I] = c > 0
            hits += c > 0
    return hits


@jit()
def sweep_serial(src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row,
                 check, flags, SHEAR, ALL, DIS, INERTIA):
    """``sweep`` on one thread: small lattices, where threads cost more than they save."""
    hits = 0
    for I in range(1, src.shape[0] - 1):
        c = sweep_column(I, src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row, check,
                         SHEAR, ALL, DIS, INERTIA)
        if check:
            flags[I] = c > 0
            hits += c > 0
    return hits


@jit()
def crossing_fraction(e0, e1, th):
    """Fraction of the step at which e(f) = e0 + f (e1 - e0) reaches th."""
    if e1 == e0:
        return 0.0
    f = (th - e0) / (e1 - e0)
    return min(max(f, 0.0), 1.0)

@jit()
def earliest(prev, cur, ws, wh, ths, thh, th, m_row, flags, SHEAR, ALL, DIS):
    """(f, kind, I, j) of the earliest crossing between prev and cur."""
    nc = cur.shape[0] - 2
    n = cur.shape[1] - 1
    best, kind, bi, bj = 2.0, -1, -1, -1
    for I in range(1, nc + 1):
        if flags[I] == 0:
            continue
        j0, j1 = (0, n) if ALL else (m_row, m_row + 1)
        for j in range(j0, j1):
            t = ths[I, j] if DIS else th
            e1 = ws[I, j] * (cur[I, j + 1] - cur[I, j])
            if ws[I, j] > 0 and e1 >= t:
                f = crossing_fraction(prev[I, j + 1] - prev[I, j], e1, t)
                if f < best:
                    best, kind, bi, bj = f, 0, I, j
        if SHEAR:
            for j in range(1, n):
                t = thh[I, j] if DIS else th
                # same expression as the sweep's check, so both agree exactly
                hl = wh[I, j] * (cur[I - 1, j] - cur[I, j])
                if wh[I, j] > 0 and (hl >= t or hl <= -t):
                    e0 = prev[I - 1, j] - prev[I, j]
                    f = crossing_fraction(e0, hl, t if hl > 0 else -t)
                    if f < best:
                        best, kind, bi, bj = f, 1, I, j
    return best, kind, bi, bj

@jit(parallel=True)
def interpolate(prev, cur, vprev, vcur, f, INERTIA):
    """prev <- prev + f (cur - prev): the state a fraction f into the step."""
    nc = cur.shape[0] - 2
    n = cur.shape[1] - 1
    for I in prange(1, nc + 1):
        for j in range(1, n):
            prev[I, j] += f * (cur[I, j] - prev[I, j])
            if INERTIA:
                vprev[I, j] = vcur[I, j]

@jit()
def all_finite(u):
    nc = u.shape[0] - 2
    s = 0.0
    for I in range(1, nc + 1):
        s += u[I, 1]
        s += u[I, u.shape[1] // 2]
    return abs(s) < np.inf  # False for NaN and inf (isfinite folds under fastmath)

@jit(parallel=True)
def all_finite_full(u):
    nc = u.shape[0] - 2
    bad = 0
    for I in prange(1, nc + 1):
        s = 0.0
        for j in range(u.shape[1]):
            s += u[I, j]
        if not abs(s) < np.inf:
            bad += 1
    return bad == 0

@jit()
def advance(buf, vbuf, ws, wh, ths, thh, th, c, dt, mu, m_row, ist, fst,
            flags, ev, col_offset, max_steps, t_stop, tip_stop, stop_on_tip,
            SHEAR, ALL, DIS, INERTIA):
    """Advance up to max_steps steps of dt, or to t_stop, or to tip_stop.

    ``c = k/eta``.  Returns (stop code, steps taken).  Break events are
    appended to ``ev``; ``ist``/``fst`` carry the state between calls.
    """
    nc = buf.shape[1] - 2
    par = buf[0].size >= PARALLEL_MIN_BEADS
    step_coef = np.empty(5, buf.dtype)
    step_coef[:] = (c * dt, dt, mu, th, 0.0)
    rest_coef = step_coef.copy()
    steps = 0
    while True:
        if steps >= max_steps:
            return STOP_STEPS, steps
        if fst[TIME] >= t_stop:
            return STOP_TIME, steps
        p, cu = ist[PREV], ist[CUR]
        x = 3 - p - cu
        if par:
            hits = sweep(buf[cu], buf[x], vbuf[cu], vbuf[x], ws, wh, ths, thh,
                         step_coef, m_row, True, flags, SHEAR, ALL, DIS, INERTIA)
        else:
            hits = sweep_serial(buf[cu], buf[x], vbuf[cu], vbuf[x], ws, wh, ths, thh,
                                step_coef, m_row, True, flags, SHEAR, ALL, DIS, INERTIA)
        if hits > 0:
            f, kind, bi, bj = earliest(buf[p], buf[cu], ws, wh, ths, thh,
                                       th, m_row, flags, SHEAR, ALL, DIS)
            if kind >= 0:
                h = fst[HPREV]
                t_break = fst[TIME] - h + f * h
                interpolate(buf[p], buf[cu], vbuf[p], vbuf[cu], f, INERTIA)
                if kind == 0:
                    ws[bi, bj] = 0.0
                    ist[NSTRETCH] += 1
                else:
                    wh[bi, bj] = 0.0
                    ist[NSHEAR] += 1
                rest = (1.0 - f) * h
                rest_coef[0] = c * rest
                rest_coef[1] = rest
                sweep(buf[p], buf[cu], vbuf[p], vbuf[cu], ws, wh, ths, thh,
                      rest_coef, m_row, False, flags,
                      SHEAR, ALL, DIS, INERTIA)
                fst[HPREV] = rest
                old_tip = ist[TIP]
                tip = old_tip
                while tip <= nc and ws[tip, m_row] == 0.0:
                    tip += 1
                ist[TIP] = tip
                k = ist[NEV]
                ev[k, EV_T] = t_break
                ev[k, EV_KIND] = kind
                ev[k, EV_COL] = bi - 1 + col_offset
                ev[k, EV_ROW] = bj
                ev[k, EV_TIP] = tip - 1 + col_offset
                ist[NEV] = k + 1
                if tip > nc or tip - 1 + col_offset >= tip_stop:
                    return STOP_TIP, steps
                if k + 1 >= ev.shape[0]:
                    return STOP_EVENTS_FULL, steps
                if stop_on_tip and tip != old_tip:
                    return STOP_TIP_BREAK, steps
                continue
        ist[PREV], ist[CUR] = cu, x
        fst[TIME] += dt
        fst[HPREV] = dt
        steps += 1
        if steps % NONFINITE_EVERY == 0 and not all_finite(buf[x]):
            if not all_finite_full(buf[x]):
                return STOP_NONFINITE, steps
    return STOP_STEPS, steps


@jit()
def sweep_loop(buf, vbuf, ws, wh, ths, thh, coef, m_row, flags, steps):
    """``steps`` plain sweeps (threshold check on, no events): the benchmark's unit."""
    for s in range(steps):
        a, b = s % 2, 1 - s % 2
        sweep(buf[a], buf[b], vbuf[a], vbuf[b], ws, wh, ths, thh, coef, m_row, True, flags,
              True, True, False, False)
