"""The paper, figure by figure (``crackscope reproduce``).

One module per figure (``fig1`` … ``fig5``), the lower bound by bisection (``k1``),
the exponents and the cross-check (``beyond``), inertia (``inertia``) and the upper
bound (``upper``).  Each module may ``submit(ctx)`` V–G sweep jobs, list ``tasks(ctx)``
and ``build(ctx) -> (figures, numbers)``.  The V–G jobs and the tasks run at the
same time (a local pool, or Dask); every result is stored, so running the same
reproduction again computes nothing.  ``only`` picks modules by the name of a module,
a figure or a row of the table (:func:`selections`).  See docs/reproduction.md.
"""

from __future__ import annotations

import time
from pathlib import Path

__all__ = ["run_reproduction", "selections"]

#: longest first, so that the pool stays busy to the end
ORDER = ("point", "shape", "trace", "exponent", "static", "steady_curve", "steady_G",
         "exact_static", "probe")
#: the report's order of figures
FIGURE_ORDER = ["fig1", "fig2", "fig3", "fig4", "fig5", "nu", "inertia", "upper"]
#: figures whose id is not their module's name
FIGURE_MODULES = {"nu": ("beyond",)}


def _modules():
    from . import beyond, fig1, fig2, fig3, fig4, fig5, inertia, k1, thinstrip, upper

    return [("fig1", fig1), ("fig2", fig2), ("fig3", fig3), ("fig4", fig4), ("fig5", fig5),
            ("k1", k1), ("beyond", beyond), ("inertia", inertia), ("upper", upper), ("thin_strip", thinstrip)]


def selections() -> dict[str, tuple[str, ...]]:
    """Every name ``only`` accepts (a module, a figure, a row of the table): its modules."""
    from .report import ROW_MODULES

    out = {name: (name,) for name, _ in _modules()}
    out.update(FIGURE_MODULES)
    out.update({k: v for k, v in ROW_MODULES.items() if k not in out})
    return out


def _selected(only) -> list:
    if not only:
        return _modules()
    table = selections()
    unknown = [n for n in only if n not in table]
    if unknown:
        raise ValueError(f"unknown name {unknown[0]!r}; valid: {', '.join(table)}")
    wanted = {m for n in only for m in table[n]}
    return [(name, m) for name, m in _modules() if name in wanted]


def _compute(ctx, mods) -> tuple[list, dict]:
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
    figs.sort(key=lambda f: FIGURE_ORDER.index(f["id"]) if f["id"] in FIGURE_ORDER else 99)
    return figs, nums


def run_reproduction(plan, out: Path, store: Path, *, dask: str | None = None,
                     workers: int | None = None, quiet: bool = False, only=None,
                     started: float | None = None, command: str | None = None) -> dict:
    """Compute (or serve from the store) what the plan asks, write the report into out.

    started: ``time.monotonic()`` at the command's start, the one clock of the log lines
    and of the wall time the report states (default: now)."""
    from . import report
    from .context import Context
    from .runinfo import run_meta

    started = time.monotonic() if started is None else started
    mods = _selected(only)
    ctx = Context(plan, store, dask=dask, workers=workers, quiet=quiet, started=started)
    try:
        figs, nums = _compute(ctx, mods)
        meta = run_meta(plan, ctx, store, out, only=only, dask=dask, command=command)
    finally:
        ctx.close()  # the workers end before the report's clock stops
    doc = report.write(out, figs, nums, meta, clock=lambda: time.monotonic() - started)
    ctx.log(f"report written to {out} in {meta['wall_s']:.1f} s; computed "
            f"{meta['points']['computed']} of {meta['points']['total']} V-G points and "
            f"{meta['tasks']['computed']} of {meta['tasks']['total']} tasks, the rest "
            f"from the store {store}")
    return doc
