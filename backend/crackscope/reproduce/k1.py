"""k1 from time stepping: bisection on eps0 between arrested and propagating cracks.

Each probe runs the strip (float32, dt at the Euler limit, a moving window 2L
behind and 1L ahead, no steady stop, no dt extrapolation) until the crack has advanced ``max(8, L/4d)`` sites
(propagating) or no bond has broken for one strip relaxation time (L/d)^2 eta/k
(arrested).  Every round probes the two trisection points of the bracket (two
workers), so the bracket in k1 = (G/G0) L/d shrinks threefold per round.
"""

from __future__ import annotations

from .plan import eps0_for, strip

BRACKET = (1.6, 3.4)  # in k1 = (G/G0) L/d


def _probe(pl, k1: float):
    n = pl.k1_n
    p = strip(float(n), eps0=eps0_for(k1 / n, 0.35))
    return ("probe", {"params": p.model_dump(), "accuracy": "preview", "steady_tol": None,
                      "dt_frac": 1.0, "dtype": "float32", "window": [2.0, 1.0, 0.25],
                      "extrapolate": False, "advance": max(8, n // 4)})


def tasks(ctx):
    return []  # sequential: run in build


def build(ctx):
    pl = ctx.plan
    n = pl.k1_n
    lo, hi = BRACKET
    probes = []
    for _ in range(pl.k1_rounds):
        a, b = lo + (hi - lo) / 3, lo + 2 * (hi - lo) / 3
        a, b = float(f"{a:.6g}"), float(f"{b:.6g}")
        ra, rb = ctx.tasks([_probe(pl, a), _probe(pl, b)])
        probes += [{"k1": a, **ra}, {"k1": b, **rb}]
        if ra["propagates"]:
            hi = a
        elif rb["propagates"]:
            lo, hi = a, b
        else:
            lo = b
    static = ctx.tasks([("static", {"params": strip(float(n), eps0=0.1).model_dump()}),
                        ("exact_static", {"n": n})])
    k1 = 0.5 * (lo + hi)
    nums = {"L_over_d": n, "k1": k1, "k1_lo": lo, "k1_hi": hi, "half_width": 0.5 * (hi - lo),
            "k1_static_same_lattice": n / static[0]["sigma_M_over_sigma0"] ** 2,
            "k1_exact_semi_infinite": static[1]["k1"], "probes": probes,
            "method": __doc__.strip().splitlines()[0]}
    return [], nums
