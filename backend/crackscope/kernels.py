"""Compiled kernels: the only module (with ``jit``) that knows about numba.

The lattice is stored column-major with one ghost column on each side:
``u[I, j]`` is bead column ``I - 1`` (``I = 1 .. nc``) and row ``j = 0 .. n``.

* ``ws[I, j]`` is 1 while the stretch bond (I, j)-(I, j+1) is intact (row n: 0).
* ``wh[I, j]`` is 1 while the shear bond (I-1, j)-(I, j) is intact; the ghost
  columns' bonds (``wh[1]`` and ``wh[nc + 1]``) are 0, which makes free edges.
  Both masks are one byte per bond (uint8): a sweep streams the state and
  two bytes per bead, and columns with every bond intact skip the masks.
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
``DIS`` (per-bond thresholds), ``INERTIA`` (bead mass) and ``ENERGY`` (the
energy budget).  They are invariant in every loop, so LLVM unswitches the loops
and a switched-off effect costs no work per bead
(``benchmarks/bench_scene_overhead.py`` measures it).

Step sizes.  ``hc = h k/eta`` is the *reduced* step, passed in exactly (not as
a product of ``k/eta`` and ``dt``), and the length of the last (sub)step is
kept as a fraction ``g`` of ``dt`` (``fst[HPREV]``).  The displacement history
then depends on ``hc``, ``eps0 d`` and ``eps_c d`` only, so the exact
symmetries of docs/physics.md hold bit for bit in ``u`` (times differ by rounding).

Inertia.  ``m u'' + eta u' = k lap u`` is integrated semi-implicitly:
``v' = (mu v + h c lap)/(mu + h)``, ``u' = u + h v'`` (``mu = m/eta``,
``c = k/eta``), stable for ``8 k h^2 - 2 eta h - 4 m < 0`` and forward Euler at
``m = 0``.  With inertia a break inside a step is located on the path of a
*genuine* sub-step of size ``f h`` (a quadratic in ``f``), and the state at the
break instant is that sub-step, so every piece of a split step is a step of
the integrator and the energy identity below holds for each.

Energy (``ENERGY``).  With ``delta = u' - u`` one step satisfies exactly

    U(u') + K(v') = U(u) + K(v) - [eta/h |delta|^2 - U(delta) + m/2 |v' - v|^2]

(``U(delta)`` is the elastic energy of the increment, ``K`` the kinetic
energy), because ``eta delta/h + m (v' - v)/h = -grad U(u)`` and ``U`` is
quadratic.  The bracket is the step's dissipation.  Overdamped it is >= 0
whenever the step is stable (``U(delta) <= 4k |delta|^2 <= eta/h |delta|^2``);
with inertia and ``h > eta/(4k)`` (heavy beads) ``U + K`` is not monotone step
by step (like symplectic Euler the scheme keeps a slightly different energy),
so a step's bracket can be slightly negative while the sum stays exact.  ``est`` collects
the cumulative dissipation D and the elastic energy B of the broken bonds at
their break instants, so that U(0) + K(0) = U + K + D + B to rounding.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import get_num_threads, prange, set_num_threads, types
from numba.core import cgutils
from numba.extending import intrinsic

from .jit import jit


@intrinsic
def ticks(typingctx):
    """The CPU's time-stamp counter (wall-clock ticks, a few ns to read)."""
    def codegen(context, builder, sig, args):
        fnty = ir.FunctionType(ir.IntType(64), [])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.readcyclecounter")
        return builder.call(fn, [])
    return types.int64(), codegen


@jit()
def read_ticks():
    return ticks()

# indices of the integer state vector ``ist``
CUR, PREV, TIP, NEV, NSTRETCH, NSHEAR = range(6)
# indices of the float state vector ``fst``: the time, the last (sub)step, and
# the tick counts of the compiled loop (all of it, accepted sweeps, steps with a
# break, and of those the serial part: the crossing search and the bookkeeping)
TIME, HPREV, T_ALL, T_SWEEP, T_BREAK, T_SERIAL = range(6)
FST_FIELDS = 6
# stop codes returned by the advance loop
STOP_STEPS, STOP_EVENTS_FULL, STOP_TIP, STOP_NONFINITE, STOP_TIP_BREAK, STOP_TIME = range(6)
#: a bond broke at or beyond ``front_stop`` while the tip stayed behind it
STOP_AHEAD = 6
#: a crack-layer bond that breaks at most this many sites ahead of the tip takes
#: the tip with it; the intact bonds it jumps are a ligament (docs/physics.md)
LIGAMENT_MAX = 8
# event record columns
EV_T, EV_KIND, EV_COL, EV_ROW, EV_TIP = range(5)
EVENT_FIELDS = 5
NONFINITE_EVERY = 64
# indices of the float64 energy vector ``est``
E_DISS, E_BROKEN, E_LAST_A, E_LAST_Q, E_LAST_D = range(5)
ENERGY_FIELDS = 5
#: below this many beads a step runs on one thread (the parallel kernels are
#: the only ones: numba proves their arrays free of aliasing, which LLVM needs
#: to vectorise the sweep, and on one thread they cost nothing extra)
PARALLEL_MIN_BEADS = 40_000


def threads_for_beads(beads: int) -> int:
    """Threads the kernels run on for a lattice of ``beads`` beads."""
    return get_num_threads() if beads >= PARALLEL_MIN_BEADS else 1


@jit(inline="always")
def bead(I, j, src, dst, vsrc, vdst, sp_on, sm_on, hl_on, hr_on, ths, thh,
         hc, h, mu, th, z, SHEAR, ALL, DIS, INERTIA):
    """Step bead (I, j) into dst; return whether a bond it checks crosses.

    ``*_on`` say which of its four bonds are intact; a broken bond's
    difference is the zero ``z`` of the state's dtype, so float32 stays float32.
    """
    uc = src[I, j]
    sp = src[I, j + 1] - uc if sp_on else z  # loads under the condition: LLVM masks them
    sm = src[I, j - 1] - uc if sm_on else z
    hl = src[I - 1, j] - uc if hl_on else z
    hr = src[I + 1, j] - uc if hr_on else z
    lap = sp + sm + hl + hr
    if INERTIA:
        v = (mu * vsrc[I, j] + hc * lap) / (mu + h)
        vdst[I, j] = v
        dst[I, j] = uc + h * v
    else:
        dst[I, j] = uc + hc * lap
    if ALL:
        if DIS:
            if SHEAR:
                return (sp >= ths[I, j]) | (hl >= thh[I, j]) | (hl <= -thh[I, j])
            return sp >= ths[I, j]
        if SHEAR:
            return (sp >= th) | (hl >= th) | (hl <= -th)
        return sp >= th
    return False


@jit(inline="always")
def column_beads(I, src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row, clean,
                 SHEAR, ALL, DIS, INERTIA):
    """Step the free beads of column I; return whether a bond they check crosses.

    A *clean* column (``column_is_clean``) has every bond intact but perhaps
    its crack-layer bond: it reads no masks (the crack layer's is one byte).
    Nothing in its loop is wider than 32 bits (the row test in int32, a boolean
    for the crossings), so float32 gets vectors twice as many lanes wide as
    float64 (an int64 row test would set the width at four).
    """
    hc, h, mu, th, z = coef[0], coef[1], coef[2], coef[3], coef[4]
    n = src.shape[1] - 1
    crossed = False
    if clean:
        m0, m1 = np.int32(m_row), np.int32(m_row + 1)  # the rows the crack layer joins
        wm = ws[I, m_row] != 0
        for j in range(1, n):
            jj = np.int32(j)
            crossed |= bead(I, j, src, dst, vsrc, vdst, (jj != m0) | wm, (jj != m1) | wm,
                            True, True, ths, thh, hc, h, mu, th, z, SHEAR, ALL, DIS, INERTIA)
    else:
        for j in range(1, n):
            crossed |= bead(I, j, src, dst, vsrc, vdst, ws[I, j], ws[I, j - 1], wh[I, j],
                            wh[I + 1, j], ths, thh, hc, h, mu, th, z, SHEAR, ALL, DIS, INERTIA)
    return crossed


@jit(inline="always")
def sweep_column(I, src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row, check, clean,
                 SHEAR, ALL, DIS, INERTIA):
    """Step column I of src into dst; return whether a bond of src crosses.

    The effects get loops of their own, with the flags as constants: LLVM
    vectorises those, where it would not unswitch them all.  Disorder changes
    only the check, so it stays a flag inside the plain loops, and the update
    is the same code with and without it."""
    if INERTIA:
        crossed = column_beads(I, src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row, clean,
                               SHEAR, ALL, DIS, True)
    elif ALL and SHEAR:
        crossed = column_beads(I, src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row, clean,
                               True, True, DIS, False)
    elif ALL:
        crossed = column_beads(I, src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row, clean,
                               False, True, DIS, False)
    else:
        crossed = column_beads(I, src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row, clean,
                               False, False, False, False)
    if not check:
        return False
    th, z = coef[3], coef[4]
    j = 0 if ALL else m_row  # with ALL the grip row's bond, else the crack layer's alone
    e = src[I, j + 1] - src[I, j] if ws[I, j] else z
    return crossed | (e >= (ths[I, j] if DIS else th))


@jit(inline="always")
def column_is_clean(I, ws, wh, m_row):
    """1 if every bond column I's update reads is intact, but perhaps its
    crack-layer bond."""
    n = ws.shape[1] - 1
    if m_row < 0 or m_row >= n:
        return 0
    broken = 0
    for j in range(n):
        broken += ws[I, j] == 0
    broken -= ws[I, m_row] == 0
    for j in range(1, n):
        broken += (wh[I, j] == 0) | (wh[I + 1, j] == 0)
    return 1 if broken == 0 else 0


@jit(parallel=True)
def mark_clean(ws, wh, m_row, clean):
    for I in prange(1, ws.shape[0] - 1):
        clean[I] = column_is_clean(I, ws, wh, m_row)


@jit(parallel=True, exact_order=True)
def sweep(src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row,
          check, flags, clean, SHEAR, ALL, DIS, INERTIA):
    """dst = one step from src; flag the columns of src whose bonds cross.

    ``coef`` holds, in the state's dtype, (h k/eta, h, m/eta, threshold, 0):
    keeping them in that dtype keeps float32 runs in float32 arithmetic.
    ``clean`` marks the columns of ``column_is_clean``.
    Returns the number of flagged columns.
    """
    hits = 0
    for I in prange(1, src.shape[0] - 1):
        c = sweep_column(I, src, dst, vsrc, vdst, ws, wh, ths, thh, coef, m_row, check,
                         clean[I], SHEAR, ALL, DIS, INERTIA)
        if check:
            flags[I] = c
            hits += c
    return hits


@jit()
def crossing_fraction(e0, e1, th):
    """Fraction of the step at which e(f) = e0 + f (e1 - e0) reaches th."""
    if e1 == e0:
        return 0.0
    f = (th - e0) / (e1 - e0)
    return min(max(f, 0.0), 1.0)

@jit()
def lap_at(u, ws, wh, I, j):
    """Weighted Laplacian sum at bead (I, j); 0 on the grip rows."""
    n = u.shape[1] - 1
    if j <= 0 or j >= n:
        return 0.0 * u[I, j]
    uc = u[I, j]
    return (ws[I, j] * (u[I, j + 1] - uc) + ws[I, j - 1] * (u[I, j - 1] - uc)
            + wh[I, j] * (u[I - 1, j] - uc) + wh[I + 1, j] * (u[I + 1, j] - uc))


@jit()
def substep_fraction(e0, e1, w, lb, t, hc, h, mu):
    """Fraction f of an inertial step at which a bond reaches t.

    On a sub-step of size f h from (u, v) a bond's elongation is
    e(f) = e0 + f h (mu w + f hc lb)/(mu + f h), with w and lb the bond's
    differences of v and of the Laplacian sums; e(f) = t is the quadratic
    hc h lb f^2 + h (mu w - r) f - mu r = 0, r = t - e0, whose smallest root
    in [0, 1] is taken (the linear fraction if rounding leaves none).
    """
    r = t - e0
    qa = hc * h * lb
    qb = h * (mu * w - r)
    qc = -mu * r
    best = 2.0
    if qa != 0.0:
        disc = qb * qb - 4.0 * qa * qc
        if disc >= 0.0:
            sq = np.sqrt(disc)
            q = -0.5 * (qb + sq) if qb >= 0.0 else -0.5 * (qb - sq)
            if q != 0.0:
                for root in (q / qa, qc / q):
                    if 0.0 <= root <= 1.0 + 1e-9 and root < best:
                        best = root
    elif qb != 0.0:
        root = -qc / qb
        if 0.0 <= root <= 1.0 + 1e-9:
            best = root
    if best > 1.0 + 1e-9:
        return crossing_fraction(e0, e1, t)
    return min(best, 1.0)


@jit()
def earliest(prev, cur, ws, wh, ths, thh, th, m_row, flags, SHEAR, ALL, DIS):
    """(f, kind, I, j) of the earliest crossing between prev and cur
    (overdamped: the path inside the step is the straight line)."""
    return earliest_at(prev, cur, prev, ws, wh, ths, thh, th, 0.0, 0.0, 0.0, m_row, flags,
                       SHEAR, ALL, DIS, False)


@jit()
def earliest_at(prev, cur, vprev, ws, wh, ths, thh, th, hc, h, mu, m_row, flags,
                SHEAR, ALL, DIS, INERTIA):
    """(f, kind, I, j) of the earliest crossing between prev and cur.

    With inertia the path inside the step is that of a sub-step (see
    ``substep_fraction``); ``hc`` and ``h`` are the reduced and the true length
    of the step prev -> cur and ``vprev`` the velocities at prev.
    """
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
                e0 = prev[I, j + 1] - prev[I, j]
                if INERTIA:
                    w = vprev[I, j + 1] - vprev[I, j]
                    lb = lap_at(prev, ws, wh, I, j + 1) - lap_at(prev, ws, wh, I, j)
                    f = substep_fraction(e0, e1, w, lb, t, hc, h, mu)
                else:
                    f = crossing_fraction(e0, e1, t)
                if f < best:
                    best, kind, bi, bj = f, 0, I, j
        if SHEAR:
            for j in range(1, n):
                t = thh[I, j] if DIS else th
                # same expression as the sweep's check, so both agree exactly
                hl = wh[I, j] * (cur[I - 1, j] - cur[I, j])
                if wh[I, j] > 0 and (hl >= t or hl <= -t):
                    e0 = prev[I - 1, j] - prev[I, j]
                    ts = t if hl > 0 else -t
                    if INERTIA:
                        w = vprev[I - 1, j] - vprev[I, j]
                        lb = lap_at(prev, ws, wh, I - 1, j) - lap_at(prev, ws, wh, I, j)
                        f = substep_fraction(e0, hl, w, lb, ts, hc, h, mu)
                    else:
                        f = crossing_fraction(e0, hl, ts)
                    if f < best:
                        best, kind, bi, bj = f, 1, I, j
    return best, kind, bi, bj

@jit(inline="always")
def interpolate_column(I, prev, cur, vprev, vcur, f, INERTIA):
    for j in range(1, cur.shape[1] - 1):
        prev[I, j] += f * (cur[I, j] - prev[I, j])
        if INERTIA:
            vprev[I, j] = vcur[I, j]


@jit(parallel=True)
def interpolate(prev, cur, vprev, vcur, f, INERTIA):
    """prev <- prev + f (cur - prev): the state a fraction f into the step."""
    for I in prange(1, cur.shape[0] - 1):
        interpolate_column(I, prev, cur, vprev, vcur, f, INERTIA)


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

@jit(inline="always")
def energy_column(I, src, dst, vsrc, vdst, ws, wh, INERTIA):
    """Column I's share of the step sums of ``step_energy``."""
    n = src.shape[1] - 1
    a = 0.0
    q = 0.0
    kv = 0.0
    for j in range(1, n):
        dc = np.float64(dst[I, j]) - np.float64(src[I, j])
        du = np.float64(dst[I, j + 1]) - np.float64(src[I, j + 1])
        dl = np.float64(dst[I - 1, j]) - np.float64(src[I - 1, j])
        a += dc * dc
        es = ws[I, j] * (du - dc)
        eh = wh[I, j] * (dl - dc)
        q += es * es + eh * eh
        if INERTIA:
            dv = np.float64(vdst[I, j]) - np.float64(vsrc[I, j])
            kv += dv * dv
    # the stretch bond from the lower grip row (its lower end never moves)
    e0 = ws[I, 0] * (np.float64(dst[I, 1]) - np.float64(src[I, 1]))
    return a, q + e0 * e0, kv


@jit(parallel=True)
def step_energy(src, dst, vsrc, vdst, ws, wh, INERTIA):
    """Sums for the dissipation of the step src -> dst (see the module doc):
    (sum delta^2, sum over intact bonds of (bond difference of delta)^2,
    sum (v' - v)^2), delta = dst - src, accumulated in float64."""
    s2 = 0.0
    q2 = 0.0
    k2 = 0.0
    for I in prange(1, src.shape[0] - 1):
        a, q, kv = energy_column(I, src, dst, vsrc, vdst, ws, wh, INERTIA)
        s2 += a
        q2 += q
        k2 += kv
    return s2, q2, k2


@jit()
def _energy_step(buf, vbuf, a, b, ws, wh, est, h, k, eta, mu, INERTIA):
    """Add the dissipation of the step buf[a] -> buf[b] of length h to est."""
    s2, q2, k2 = step_energy(buf[a], buf[b], vbuf[a], vbuf[b], ws, wh, INERTIA)
    A = eta / h * s2 if h > 0 else 0.0
    Q = 0.5 * k * q2
    D = A - Q + (0.5 * mu * eta * k2 if INERTIA else 0.0)
    est[E_DISS] += D
    est[E_LAST_A] = A
    est[E_LAST_Q] = Q
    est[E_LAST_D] = D


@jit()
def advance(buf, vbuf, ws, wh, ths, thh, th, hc, dt, mu, m_row, ist, fst,
            flags, ev, col_offset, max_steps, t_stop, tip_stop, front_stop, stop_on_tip,
            SHEAR, ALL, DIS, INERTIA, est, k, eta, ENERGY):
    """Advance up to max_steps steps of dt, or to t_stop, or to tip_stop, or
    until a bond breaks at or beyond the global column front_stop.

    ``hc = dt k/eta`` (the reduced step, given exactly); ``fst[HPREV]`` is the
    length of the last (sub)step as a fraction of dt.  Returns (stop code,
    steps taken).  Break events are appended to ``ev``; ``ist``/``fst`` (and
    ``est`` with ENERGY) carry the state between calls.
    """
    t0 = ticks()
    code, steps = _advance(buf, vbuf, ws, wh, ths, thh, th, hc, dt, mu, m_row, ist, fst,
                           flags, ev, col_offset, max_steps, t_stop, tip_stop, front_stop,
                           stop_on_tip,
                           SHEAR, ALL, DIS, INERTIA, est, k, eta, ENERGY)
    fst[T_ALL] += ticks() - t0
    return code, steps


@jit()
def _advance(buf, vbuf, ws, wh, ths, thh, th, hc, dt, mu, m_row, ist, fst,
             flags, ev, col_offset, max_steps, t_stop, tip_stop, front_stop, stop_on_tip,
             SHEAR, ALL, DIS, INERTIA, est, k, eta, ENERGY):
    nc = buf.shape[1] - 2
    step_coef = np.empty(5, buf.dtype)
    step_coef[:] = (hc, dt, mu, th, 0.0)
    rest_coef = step_coef.copy()
    part_coef = step_coef.copy()
    clean = np.zeros(buf.shape[1], np.uint8)
    mark_clean(ws, wh, m_row, clean)
    steps = 0
    while True:
        if steps >= max_steps:
            return STOP_STEPS, steps
        if fst[TIME] >= t_stop:
            return STOP_TIME, steps
        if ist[NEV] >= ev.shape[0]:  # no row left for a break (a stop for the tip came first)
            return STOP_EVENTS_FULL, steps
        p, cu = ist[PREV], ist[CUR]
        x = 3 - p - cu
        t_step = ticks()
        hits = sweep(buf[cu], buf[x], vbuf[cu], vbuf[x], ws, wh, ths, thh,
                      step_coef, m_row, True, flags, clean, SHEAR, ALL, DIS, INERTIA)
        if hits > 0:
            g = fst[HPREV]
            t_serial = ticks()
            f, kind, bi, bj = earliest_at(buf[p], buf[cu], vbuf[p], ws, wh, ths, thh,
                                          th, hc * g, dt * g, mu, m_row, flags,
                                          SHEAR, ALL, DIS, INERTIA)
            fst[T_SERIAL] += ticks() - t_serial
            if kind >= 0:
                t_break = fst[TIME] - g * dt + f * g * dt
                if ENERGY:  # take back the last step's dissipation
                    est[E_DISS] -= est[E_LAST_D]
                if INERTIA:
                    # the state at the break: a sub-step f g dt from prev, into x
                    part_coef[0] = hc * (f * g)
                    part_coef[1] = dt * (f * g)
                    sweep(buf[p], buf[x], vbuf[p], vbuf[x], ws, wh, ths, thh,
                           part_coef, m_row, False, flags, clean, SHEAR, ALL, DIS, INERTIA)
                    if ENERGY:
                        _energy_step(buf, vbuf, p, x, ws, wh, est, dt * (f * g), k, eta,
                                     mu, INERTIA)
                    b = x
                else:
                    interpolate(buf[p], buf[cu], vbuf[p], vbuf[cu], f, False)
                    if ENERGY:  # the step's first part is the fraction f of it
                        est[E_DISS] += f * est[E_LAST_A] - f * f * est[E_LAST_Q]
                    b = p
                if kind == 0:
                    e = buf[b][bi, bj + 1] - buf[b][bi, bj]
                    ws[bi, bj] = 0
                    if bj != m_row:
                        clean[bi] = 0
                    ist[NSTRETCH] += 1
                else:
                    e = buf[b][bi - 1, bj] - buf[b][bi, bj]
                    wh[bi, bj] = 0
                    clean[bi] = 0
                    clean[bi - 1] = 0
                    ist[NSHEAR] += 1
                if ENERGY:
                    est[E_BROKEN] += 0.5 * k * np.float64(e) * np.float64(e)
                rest = (1.0 - f) * g
                rest_coef[0] = hc * rest
                rest_coef[1] = dt * rest
                sweep(buf[b], buf[cu], vbuf[b], vbuf[cu], ws, wh, ths, thh,
                       rest_coef, m_row, False, flags, clean, SHEAR, ALL, DIS, INERTIA)
                if ENERGY:
                    _energy_step(buf, vbuf, b, cu, ws, wh, est, dt * rest, k, eta, mu, INERTIA)
                t_serial = ticks()
                ist[PREV] = b
                fst[HPREV] = rest
                old_tip = ist[TIP]
                tip = old_tip
                if kind == 0 and bj == m_row and old_tip < bi <= old_tip + LIGAMENT_MAX:
                    tip = bi + 1
                while tip <= nc and ws[tip, m_row] == 0:
                    tip += 1
                ist[TIP] = tip
                n_ev = ist[NEV]
                ev[n_ev, EV_T] = t_break
                ev[n_ev, EV_KIND] = kind
                ev[n_ev, EV_COL] = bi - 1 + col_offset
                ev[n_ev, EV_ROW] = bj
                ev[n_ev, EV_TIP] = tip - 1 + col_offset
                ist[NEV] = n_ev + 1
                t_end = ticks()
                fst[T_SERIAL] += t_end - t_serial
                fst[T_BREAK] += t_end - t_step
                if tip > nc or tip - 1 + col_offset >= tip_stop:
                    return STOP_TIP, steps
                if bi - 1 + col_offset >= front_stop:
                    return STOP_AHEAD, steps
                if n_ev + 1 >= ev.shape[0]:
                    return STOP_EVENTS_FULL, steps
                if stop_on_tip and tip != old_tip:
                    return STOP_TIP_BREAK, steps
                continue
        if ENERGY:
            _energy_step(buf, vbuf, cu, x, ws, wh, est, dt, k, eta, mu, INERTIA)
        ist[PREV], ist[CUR] = cu, x
        fst[TIME] += dt
        fst[HPREV] = 1.0
        fst[T_SWEEP] += ticks() - t_step
        steps += 1
        if steps % NONFINITE_EVERY == 0 and not all_finite(buf[x]):
            if not all_finite_full(buf[x]):
                return STOP_NONFINITE, steps
    return STOP_STEPS, steps


@jit()
def sweep_loop(buf, vbuf, ws, wh, ths, thh, coef, m_row, flags, steps, ALL):
    """``steps`` plain sweeps (threshold check on, no events): the benchmark's unit.
    ``ALL``: every bond is checked (shear ones too), else the crack layer only."""
    clean = np.zeros(buf.shape[1], np.uint8)
    mark_clean(ws, wh, m_row, clean)
    for s in range(steps):
        a, b = s % 2, 1 - s % 2
        sweep(buf[a], buf[b], vbuf[a], vbuf[b], ws, wh, ths, thh, coef, m_row, True, flags,
              clean, ALL, ALL, False, False)
