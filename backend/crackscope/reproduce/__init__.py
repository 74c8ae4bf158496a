"""``crackscope reproduce [--quick] [--out DIR] [--dask ADDRESS]``: the paper, figure by figure.

One module per figure (``fig1`` … ``fig5``), the lower bound by bisection (``k1``),
the exponents and the cross-check (``beyond``), inertia (``inertia``) and the upper
bound (``upper``).  Each module may ``submit(ctx)`` V–G sweep jobs, list ``tasks(ctx)``
and ``build(ctx) -> (figures, numbers)``.  The V–G jobs and the tasks run at the
same time (a local pool, or Dask); every result is stored, so running the same
reproduction again computes nothing.  See docs/reproduction.md.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from .plan import PLANS

__all__ = ["reproduce_main", "run_reproduction"]

#: longest first, so that the pool stays busy to the end
ORDER = ("point", "shape", "trace", "exponent", "static", "steady_curve", "steady_G",
         "exact_static", "probe")


def _modules():
    from . import beyond, fig1, fig2, fig3, fig4, fig5, inertia, k1, upper

    return [("fig1", fig1), ("fig2", fig2), ("fig3", fig3), ("fig4", fig4), ("fig5", fig5),
            ("k1", k1), ("beyond", beyond), ("inertia", inertia), ("upper", upper)]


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


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise ValueError(message)


def reproduce_main(argv) -> int:
    ap = _Parser(prog="crackscope reproduce",
                 description="regenerate the paper's figures and numbers beside ours")
    ap.add_argument("--quick", action="store_true", help="reduced sweeps, smaller strips")
    ap.add_argument("--out", default=None, metavar="DIR")
    ap.add_argument("--dask", default=None, metavar="ADDRESS", help="run on a Dask scheduler")
    ap.add_argument("--store", default=None, metavar="PATH",
                    help="SQLite store (default DIR/store.db); shared stores reuse points")
    ap.add_argument("--workers", type=int, default=None, help="local worker processes (2)")
    ap.add_argument("--quiet", action="store_true")
    try:
        a = ap.parse_args(list(argv))
        plan = PLANS["quick" if a.quick else "full"]
        out = Path(a.out or ("reproduction-quick" if a.quick else "reproduction"))
        if out.exists() and not out.is_dir():
            raise ValueError(f"--out: {out} exists and is not a directory")
        if a.workers is not None and not 1 <= a.workers <= 256:
            raise ValueError(f"--workers: must be in 1..256, got {a.workers}")
        if a.dask is not None and not a.dask.strip():
            raise ValueError("--dask: give a scheduler address, e.g. tcp://host:8786")
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ValueError(f"--out: cannot create {out}: {exc.strerror}") from None
        store = Path(a.store) if a.store else out / "store.db"
    except SystemExit as e:  # --help
        return int(e.code or 0)
    except ValueError as e:
        print(f"crackscope reproduce: error: {str(e).splitlines()[0]}", file=sys.stderr)
        return 2
    if a.dask:
        try:
            import distributed  # noqa: F401
        except ImportError:
            print("crackscope reproduce: error: --dask needs the 'distributed' package",
                  file=sys.stderr)
            return 2
    try:
        doc = run_reproduction(plan, out, store, dask=a.dask, workers=a.workers, quiet=a.quiet)
    except OSError as exc:
        if a.dask:
            print(f"crackscope reproduce: error: cannot reach the Dask scheduler {a.dask}: "
                  f"{exc}", file=sys.stderr)
            return 2
        raise
    from .report import markdown_table

    print(markdown_table(doc["table"]))
    print(f"checks: {doc['checks']}")
    print(f"report: {out / 'index.html'}")
    return 0
