"""What a report says about its own run: the plan, the code, the machine, the wall time
(the log's clock), what came from the store, and how to run it again."""

from __future__ import annotations

import html
import os
import shlex
import subprocess
from pathlib import Path

from .. import __version__
from .plan import describe

PACKAGE = Path(__file__).resolve().parents[1]


def code_version() -> str:
    """crackscope's version, and the commit of its checkout (with local changes) if any."""
    def git(*args):
        return subprocess.run(["git", "-C", str(PACKAGE), *args], capture_output=True,
                              text=True, timeout=10)
    try:
        rev = git("rev-parse", "--short=12", "HEAD")
        tracked = git("ls-files", "--error-unmatch", "__init__.py")  # not a repo around a venv
        if rev.returncode or tracked.returncode:
            return __version__
        changed = git("status", "--porcelain", "--untracked-files=no", "--", str(PACKAGE))
    except (OSError, subprocess.SubprocessError):
        return __version__
    dirty = " with local changes" if changed.stdout.strip() else ""
    return f"{__version__} (commit {rev.stdout.strip()}{dirty})"


def cores() -> str:
    n = os.cpu_count() or 0
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else n
    return f"{n}" if usable == n else f"{usable} usable of {n}"


def rerun_command(plan, out: Path, store: Path, only, dask) -> str:
    if plan.name not in ("quick", "full"):
        return (f"from Python: run_reproduction(PLANS[{plan.name!r}], Path({str(out)!r}), "
                f"Path({str(store)!r}))")
    flags = ["--quick"] if plan.name == "quick" else []
    flags += ["--only", ",".join(only)] if only else []
    flags += ["--out", str(out)]
    flags += [] if Path(store) == Path(out) / "store.db" else ["--store", str(store)]
    flags += ["--dask", dask] if dask else []
    return shlex.join(["crackscope", "reproduce", *flags])


def run_meta(plan, ctx, store: Path, out: Path, *, only, dask, command) -> dict:
    tasks_total = len(ctx.cache.asked)
    return {"plan": plan.name, "plan_summary": describe(plan),
            "only": list(only) if only else None, "code_version": code_version(),
            "cores": cores(), "store": str(store),
            "executor": "dask " + dask if dask else f"local pool x{ctx.workers}",
            "points": {"computed": ctx.computed_points, "total": ctx.total_points},
            "tasks": {"computed": ctx.cache.computed, "total": tasks_total},
            "points_computed": ctx.computed_points, "tasks_computed": ctx.cache.computed,
            "store_counts": ctx.cache.counts(),
            "command": command or rerun_command(plan, out, store, only, dask)}


def header_html(meta: dict) -> str:
    """The report's first screen: what was run, on what, how long, how to run it again."""
    e = html.escape
    what = {"full": "the full reproduction", "quick": "the quick reproduction (--quick)"}.get(
        meta["plan"], f"the {meta['plan']} plan")
    only = (f"<b>only {e(', '.join(meta['only']))}</b> of " if meta["only"] else "every figure "
            "and number of ")
    pts, tks = meta["points"], meta["tasks"]
    rows = [("What was run", f"{only}{e(what)}: {e(meta['plan_summary'])}"),
            ("Code", f"crackscope {e(meta['code_version'])}"),
            ("Machine", f"{e(meta['cores'])} cores; {e(meta['executor'])}"),
            ("Wall time", f"{meta['wall_s']:.1f} s from the command's start to this page "
                          "(the clock of the log's lines)"),
            ("Computed", f"{pts['computed']} of {pts['total']} V–G points and "
                         f"{tks['computed']} of {tks['total']} tasks; the rest came from the "
                         f"store <code>{e(meta['store'])}</code>"),
            ("Rerun", f"<code>{e(meta['command'])}</code> (on the same store it computes "
                      "nothing; <code>--only NAME</code> makes one figure or table row)")]
    body = "".join(f"<tr><th>{k}</th><td>{v}</td></tr>" for k, v in rows)
    return f"<table id='run'>{body}</table>"
