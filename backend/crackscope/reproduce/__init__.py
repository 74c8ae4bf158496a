"""The paper, figure by figure (``crackscope reproduce``).

One module per figure (``fig1`` … ``fig5``), the lower bound by bisection (``k1``),
the exponents and the cross-check (``beyond``), inertia (``inertia``) and the upper
bound (``upper``).  Each module may ``submit(ctx)`` V–G sweep jobs, list ``tasks(ctx)``
and ``build(ctx) -> (figures, numbers)``.  The V–G jobs and the tasks run at the
same time (a local pool, or Dask); every result is stored, so running the same
reproduction again computes nothing.  See docs/reproduction.md.
"""

from __future__ import annotations

import time
from pathlib import Path

__all__ = ["run_reproduction"]

#: longest first, so that the pool stays busy to the end
ORDER = ("point", "shape", "trace", "exponent", "static", "steady_curve", "steady_G",
         "exact_static", "probe")


def _modules():
    from . import beyond, fig1, fig2, fig3, fig4, fig5, inertia, k1, thinstrip, upper

    return [("fig1", fig1), ("fig2", fig2), ("fig3", fig3), ("fig4", fig4), ("fig5", fig5),
            ("k1", k1), ("beyond", beyond), ("inertia", inertia), ("upper", upper), ("thin_strip", thinstrip)]


def run_reproduction(plan, out: Path, store: Path, *, dask: str | None = None,
                     workers: int | None = None, quiet: bool = False) -> dict:
    from . import report
    from .context import Context

    t0 = time.perf_counter()
    ctx = Context(plan, store, dask=dask, workers=workers, quiet=quiet)
    try:
        mods = _modules()
        for _, m in mods:
            if hasattr(m, "submit"):
                m.submit(ctx)
        ctx.log(f"{len(ctx.jobs)} V-G jobs submitted")
        items = [t for _, m in mods for t in m.tasks(ctx)]
        items.sort(key=lambda t: ORDER.index(t[0]) if t[0] in ORDER else len(ORDER))
        ctx.tasks(items)
        ctx.wait_jobs()
        ctx.close_jobs()
        figs, nums = [], {}
        for name, m in mods:
            f, n = m.build(ctx)
            figs += f
            nums[name] = n
        order = ["fig1", "fig2", "fig3", "fig4", "fig5", "nu", "inertia", "upper"]
        figs.sort(key=lambda f: order.index(f["id"]) if f["id"] in order else 99)
        computed_points = ctx.computed_points
        meta = {"plan": plan.name, "wall_s": time.perf_counter() - t0, "store": str(store),
                "points_computed": computed_points, "tasks_computed": ctx.cache.computed,
                "executor": "dask " + dask if dask else f"local pool x{ctx.workers}",
                "store_counts": ctx.cache.counts()}
        doc = report.write(out, figs, nums, meta)
        ctx.log(f"report written to {out} ({meta['wall_s']:.0f} s)")
        return doc
    finally:
        ctx.close()
