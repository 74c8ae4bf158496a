"""``crackscope sweep``: a V–G sweep with a progress bar, written as CSV, JSON and HTML.

    crackscope sweep --eps0 0.05:0.34:12 [--E 100 --eta 80 --eps-c 0.35 --d 1 --L 200
                     --W 1600 --a0 400] [--accuracy standard] [--log] [--out DIR]
                     [--server URL | --dask tcp://HOST:PORT] [--workers N] [--db PATH]

Exactly one parameter is swept: give it as ``START:STOP:NUM`` (``--log`` for log
spacing) or as a comma list ``A,B,C``; every other flag takes one number.  Locally the
sweep runs through the same job runner and SQLite store as the server (so finished
points are served from the store); ``--server`` submits it to a running server instead.
Bad input: exit status 2 and one line on stderr.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import signal
import sys
import time
from pathlib import Path

from pydantic import ValidationError

FLAGS = {"--E": "E", "--eta": "eta", "--eps-c": "eps_c", "--d": "d", "--L": "L", "--W": "W",
         "--a0": "a0", "--eps0": "eps0"}


class UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="crackscope sweep", description="a V–G sweep over one parameter")
    for flag, field in FLAGS.items():
        ap.add_argument(flag, dest=field, default=None, metavar="X|A:B:N|A,B,...")
    ap.add_argument("--accuracy", default="standard")
    ap.add_argument("--log", action="store_true", help="log spacing for a START:STOP:NUM range")
    ap.add_argument("--out", default="sweep-out", help="output folder (default ./sweep-out)")
    ap.add_argument("--name", default=None, help="label of the job")
    ap.add_argument("--server", default=None, metavar="URL", help="submit to a running server")
    ap.add_argument("--dask", default=None, metavar="tcp://HOST:PORT",
                    help="run on a Dask scheduler (default: CRACKSCOPE_DASK_ADDRESS, "
                         "else a local process pool)")
    ap.add_argument("--workers", type=int, default=None, help="local pool size (default: cores)")
    ap.add_argument("--db", default=None, help="SQLite store (default: CRACKSCOPE_DB_PATH or "
                                               ".crackscope/crackscope.db)")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    return ap


def spec_from_args(args):
    """A SweepSpec from parsed flags; UsageError (one line) when it is not one."""
    from .spec import SweepSpec, parse_range

    base, swept = {}, []
    for flag, field in FLAGS.items():
        text = getattr(args, field)
        if text is None:
            continue
        if ":" in text:
            try:
                swept.append((flag, field, {"range": parse_range(text, args.log).model_dump()}))
            except ValueError as exc:
                raise UsageError(f"{flag}: {exc}") from None
        elif "," in text:
            try:
                vals = [float(x) for x in text.split(",") if x.strip()]
            except ValueError:
                raise UsageError(f"{flag}: not a list of numbers: {text!r}") from None
            swept.append((flag, field, {"values": vals}))
        else:
            try:
                base[field] = float(text)
            except ValueError:
                raise UsageError(f"{flag}: not a number: {text!r}") from None
    if len(swept) != 1:
        names = ", ".join(s[0] for s in swept) or "none"
        raise UsageError("sweep exactly one parameter (START:STOP:NUM or A,B,C); "
                         f"swept: {names}")
    flag, field, source = swept[0]
    try:
        spec = SweepSpec(base=base, param=field, accuracy=args.accuracy, name=args.name,
                         **source)
    except ValidationError as exc:
        e = exc.errors()[0]
        loc = [str(x) for x in e.get("loc", ())]
        if len(loc) > 1 and loc[0] == "base":
            where = "--" + loc[1].replace("_", "-")
        elif loc == ["base"]:
            where = "parameters"
        elif loc and loc[0] == "accuracy":
            where = "--accuracy"
        else:
            where = flag
        raise UsageError(f"{where}: {e['msg'].removeprefix('Value error, ')}") from None
    try:
        spec.points()
    except ValueError as exc:
        raise UsageError(f"{flag}: {getattr(exc, 'msg', exc)}") from None
    return spec


class Bar:
    def __init__(self, enabled: bool):
        self.enabled, self.t0, self.last = enabled, time.monotonic(), ""

    def show(self, done: int, failed: int, total: int, fraction: float, status: str) -> None:
        if not self.enabled:
            return
        n = int(30 * min(max(fraction, 0.0), 1.0))
        line = (f"\rsweep [{'#' * n}{'.' * (30 - n)}] {done}/{total} points"
                f"{f', {failed} failed' if failed else ''}  {status}  "
                f"{time.monotonic() - self.t0:6.1f} s")
        if line != self.last:
            sys.stderr.write(line)
            sys.stderr.flush()
            self.last = line

    def close(self) -> None:
        if self.enabled and self.last:
            sys.stderr.write("\n")
            sys.stderr.flush()


# -- running --------------------------------------------------------------------------
def run_local(spec, args, bar: Bar) -> dict:
    from .executors import make_executor
    from ..settings import get_settings
    from .jobs import JobRunner
    from .views import job_view
    from .store import Store

    settings = get_settings()
    db = args.db or str(settings.db_path)
    dask = args.dask or settings.dask_address
    try:
        executor = make_executor(dask, args.workers)
    except Exception as exc:
        raise UsageError(f"--dask: cannot reach {dask}: {exc}") from None
    store = Store(db)
    # no time limit on a point here unless CRACKSCOPE_POINT_TIMEOUT_S sets one
    timeout = settings.point_timeout_s if "point_timeout_s" in settings.model_fields_set else None
    runner = JobRunner(store, executor, point_timeout_s=timeout)
    runner.start()
    job = None
    try:
        job, _ = runner.submit(spec)

        def on_progress(r, j):
            v = job_view(store, r, j)
            p = v["progress"]
            bar.show(p["done"], p["failed"], p["total"], p["fraction"], v["status"])

        try:
            runner.wait(job["id"], on_progress=on_progress)
        except KeyboardInterrupt:
            runner.cancel(job["id"])
            raise
        view = job_view(store, runner, store.job(job["id"]))
        view["executor"] = executor.describe()
        view["computed_now"] = runner.computed
        return view
    finally:
        runner.stop()
        executor.close()
        store.close()


def run_remote(spec, args, bar: Bar) -> dict:
    import httpx

    base = args.server.rstrip("/")
    with httpx.Client(base_url=base, timeout=30.0) as c:
        try:
            r = c.post("/api/jobs", json=spec.model_dump(mode="json"))
        except httpx.HTTPError as exc:
            raise UsageError(f"--server: cannot reach {base}: {exc}") from None
        if r.status_code in (422, 429) or r.status_code >= 400:
            raise UsageError(f"--server: HTTP {r.status_code}: {_detail(r)}")
        jid = r.json()["id"]
        try:
            while True:
                v = c.get(f"/api/jobs/{jid}").json()
                p = v["progress"]
                bar.show(p["done"], p["failed"], p["total"], p["fraction"], v["status"])
                if v["status"] not in ("queued", "running"):
                    break
                time.sleep(0.5)
        except KeyboardInterrupt:
            c.delete(f"/api/jobs/{jid}")
            raise
        v["executor"] = {"kind": "server", "url": base}
        return v


def _detail(r) -> str:
    try:
        d = r.json().get("detail")
    except Exception:
        return r.text[:200]
    if isinstance(d, list) and d:
        e = d[0]
        return f"{'.'.join(map(str, e.get('loc', [])))}: {e.get('msg')}"
    return str(d)


# -- outputs ----------------------------------------------------------------------------
def write_outputs(view: dict, out: Path) -> list[Path]:
    from .views import results_csv, results_rows

    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "sweep.csv", out / "sweep.json", out / "sweep.html"]
    _atomic(paths[0], results_csv(view))
    doc = {k: view.get(k) for k in ("id", "name", "status", "spec", "progress", "executor",
                                    "created_at", "finished_at")}
    doc["points"] = results_rows(view)
    _atomic(paths[1], json.dumps(doc, indent=1, allow_nan=False, default=str))
    _atomic(paths[2], vg_figure_html(view))
    return paths


def _atomic(path: Path, text: str) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def vg_figure_html(view: dict) -> str:
    """A self-contained plotly HTML V–G figure (plotly.js inlined from the installed package)."""
    import plotly.graph_objects as go

    rows = [p for p in view["points"] if p.get("result")]
    spec = view["spec"]

    def num(x):
        return isinstance(x, (int, float)) and math.isfinite(x)

    moving = [p for p in rows if num(p["result"].get("V")) and p["result"]["V"] > 0]
    arrested = [p for p in rows if p["result"].get("stop_reason") == "arrested"]
    fig = go.Figure()
    fig.add_scatter(
        x=[p["result"]["G_over_G0"] for p in moving],
        y=[p["result"]["V_over_V0"] for p in moving], mode="markers+lines", name="V/V0",
        error_y={"type": "data", "visible": True,
                 "array": [(p["result"].get("V_err") or 0) * p["result"]["V_over_V0"]
                           / p["result"]["V"] for p in moving]},
        text=[f"{spec['param']}={p['value']:g}, {p['result']['stop_reason']}" for p in moving])
    if arrested:
        floor = min([p["result"]["V_over_V0"] for p in moving] or [1e-3]) / 3
        fig.add_scatter(x=[p["result"]["G_over_G0"] for p in arrested],
                        y=[floor] * len(arrested), mode="markers", name="arrested (V = 0)",
                        marker={"symbol": "x", "size": 10})
    base = spec.get("base", {})
    fig.update_layout(
        title=f"V–G sweep over {spec['param']} ({spec['accuracy']}): "
              + ", ".join(f"{k}={v:g}" for k, v in base.items() if k != spec["param"]),
        xaxis={"type": "log", "title": "G/G0"}, yaxis={"type": "log", "title": "V/V0"},
        template="plotly_white")
    return fig.to_html(include_plotlyjs=True, full_html=True)


# -- entry point ---------------------------------------------------------------------------
def sweep_main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = build_parser().parse_args(argv)
        spec = spec_from_args(args)
        if args.server and args.dask:
            raise UsageError("give --server or --dask, not both")
        if args.workers is not None and args.workers < 1:
            raise UsageError(f"--workers: must be at least 1, got {args.workers}")
        bar = Bar(enabled=not args.quiet)
        t0 = time.perf_counter()
        try:
            view = (run_remote if args.server else run_local)(spec, args, bar)
        finally:
            bar.close()
        wall = time.perf_counter() - t0
        paths = write_outputs(view, Path(args.out))
    except UsageError as exc:
        print(f"crackscope sweep: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("crackscope sweep: interrupted (job cancelled)", file=sys.stderr)
        return 130
    p = view["progress"]
    print(f"job {view['id']}: {view['status']}, {p['done']}/{p['total']} points "
          f"in {wall:.1f} s on {view['executor'].get('kind')}"
          + (f" ({view['computed_now']} computed, {p['done'] - view['computed_now']} "
             "from the store)" if "computed_now" in view else ""), file=sys.stderr)
    for path in paths:
        print(path)
    return 0 if view["status"] == "done" else 1


if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.default_int_handler)
    sys.exit(sweep_main())
