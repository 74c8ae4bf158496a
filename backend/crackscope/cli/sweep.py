"""``crackscope sweep``: a V–G sweep over one parameter, written as CSV, JSON and HTML.

Exactly one parameter is swept: give it as ``START:STOP:NUM`` (``--log`` for log
spacing) or as a comma list ``A,B,C``; every other flag takes one number.  Locally the
sweep runs through the same job runner and SQLite store as the server (so finished
points are served from the store); ``--server`` submits it to a running server instead.
"""

from __future__ import annotations

import time
from pathlib import Path

from ..accuracy import PRESETS, START_NAMES
from . import toolkit as T

SWEPT = "X|A:B:N|A,B,.."


def parser(name: str = "sweep") -> T.Parser:
    ap = T.Parser("sweep", "A V-G sweep over one parameter (give exactly one as a range or "
                           "a list), run as a job, written as sweep.csv, sweep.json and "
                           "sweep.html.")
    T.add_param_flags(ap, type=str, metavar=SWEPT)
    ap.add_argument("--log", action="store_true", help="log spacing for a START:STOP:NUM range")
    ap.add_argument("--accuracy", default="standard", choices=list(PRESETS),
                    help="accuracy preset of every point")
    ap.add_argument("--start", default=None, choices=list(START_NAMES),
                    help="initial state of every point (default: the preset's, steady; "
                         "homogeneous is the paper's)")
    ap.add_argument("--name", default=None, help="label of the job")
    ap.add_argument("--out", default="sweep-out", metavar="DIR", help="output folder")
    where = ap.add_argument_group("where the points run (default: a local process pool)")
    where.add_argument("--server", default=None, metavar="URL",
                       help="submit the job to a running crackscope server")
    where.add_argument("--dask", default=None, metavar="tcp://HOST:PORT",
                       help="run on a Dask scheduler (default: CRACKSCOPE_DASK_ADDRESS)")
    where.add_argument("--workers", type=T.count, default=None,
                       help="local pool size (default: one per core)")
    where.add_argument("--db", default=None, metavar="PATH",
                       help="SQLite store of the local run (default: CRACKSCOPE_DB_PATH, "
                            "else .crackscope/crackscope.db)")
    T.add_progress_flag(ap)
    ap.add_argument("--quiet", action="store_true", help="same as --no-progress")
    return ap


def spec_from_args(args):
    """A SweepSpec from parsed flags; UsageError (one line) when it is not one."""
    from pydantic import ValidationError

    from ..sweeps.spec import SpecError, SweepSpec, parse_range
    from ..validation import error_line

    base, swept = {}, []
    for field in T.FIELDS:
        text, flag = getattr(args, field), T.param_flag(field)
        if text is None:
            continue
        try:
            if ":" in text:
                swept.append((flag, field, {"range": parse_range(text, args.log).model_dump()}))
            elif "," in text:
                items = [x.strip() for x in text.split(",")]
                if "" in items:
                    raise ValueError(f"an empty value in the list {text!r} (give A,B,C)")
                swept.append((flag, field, {"values": [T.number(x) for x in items]}))
            else:
                base[field] = T.number(text)
        except ValueError as exc:  # T.BadValue too
            raise T.UsageError(f"{flag}: {exc}") from None
    if len(swept) != 1:
        names = ", ".join(s[0] for s in swept) or "none"
        raise T.UsageError(f"sweep exactly one parameter (START:STOP:NUM or A,B,C); "
                           f"swept: {names}")
    flag, field, source = swept[0]

    def rename(loc: str) -> str:
        head, _, rest = loc.partition(".")
        if head == "base":
            return T.param_flag(rest) if rest else "parameters"
        return {"accuracy": "--accuracy", "start": "--start", "name": "--name"}.get(head, flag)

    try:
        spec = SweepSpec(base=base, param=field, accuracy=args.accuracy, name=args.name,
                         start=args.start, **source)
        spec.points()
    except ValidationError as exc:
        raise T.UsageError(error_line(exc, rename)) from None
    except SpecError as exc:
        raise T.UsageError(f"{rename('.'.join(map(str, exc.loc)))}: {exc.msg}") from None
    return spec


def main(args) -> int:
    spec = spec_from_args(args)
    if args.server and args.dask:
        raise T.UsageError("give --server or --dask, not both")
    T.check_out_dir(args.out, "--out")
    if not args.server:
        from ..settings import get_settings

        args.db = args.db or str(get_settings().db_path)
        T.check_store(args.db, "--db")
    bar = T.Bar("sweep", enabled=T.progress_on(args) and not args.quiet, delay=0.0)
    t0 = time.perf_counter()
    try:
        view = (run_remote if args.server else run_local)(spec, args, bar)
    except KeyboardInterrupt:
        raise KeyboardInterrupt("job cancelled") from None
    finally:
        bar.close()
    wall = time.perf_counter() - t0
    from .sweep_report import write_outputs

    paths = write_outputs(view, Path(args.out))
    T.say(done_line(view, wall))
    for path in paths:
        print(path)
    return 0 if view["status"] == "done" else 1


def done_line(view: dict, wall: float) -> str:
    p = view["progress"]
    line = (f"job {view['id']}: {view['status']}, {p['done']}/{p['total']} points in "
            f"{wall:.1f} s on {view['executor'].get('kind')}")
    if "computed_now" in view:
        line += (f" ({view['computed_now']} computed, {p['done'] - view['computed_now']} "
                 "from the store)")
    return line


def show(bar: T.Bar, view: dict) -> None:
    p = view["progress"]
    failed = f", {p['failed']} failed" if p["failed"] else ""
    bar(p["fraction"], f"{p['done']}/{p['total']} points{failed}  {view['status']}")


# -- running --------------------------------------------------------------------------
def run_local(spec, args, bar: T.Bar) -> dict:
    from ..settings import get_settings
    from ..sweeps.executors import make_executor
    from ..sweeps.jobs import JobRunner
    from ..sweeps.store import Store
    from ..sweeps.views import job_view

    settings = get_settings()
    dask = args.dask or settings.dask_address
    try:
        executor = make_executor(dask, args.workers)
    except Exception as exc:
        raise T.UsageError(f"--dask: cannot reach {dask}: {exc}") from None
    store = Store(args.db)
    # no time limit on a point here unless CRACKSCOPE_POINT_TIMEOUT_S sets one
    timeout = settings.point_timeout_s if "point_timeout_s" in settings.model_fields_set else None
    runner = JobRunner(store, executor, point_timeout_s=timeout)
    runner.start()
    try:
        job, _ = runner.submit(spec)
        try:
            runner.wait(job["id"], on_progress=lambda r, j: show(bar, job_view(store, r, j)))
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


def run_remote(spec, args, bar: T.Bar) -> dict:
    """Submit to ``--server`` and follow the job; Ctrl-C cancels it with the token the
    submission returned (the job's owner: no other client can cancel it)."""
    import httpx

    base = args.server.rstrip("/")
    try:
        c = httpx.Client(base_url=base, timeout=30.0)
    except (httpx.InvalidURL, ValueError) as exc:
        raise T.UsageError(f"--server: not a URL: {base}: {_one_line(exc)}") from None
    try:
        try:
            r = c.post("/api/jobs", json=spec.model_dump(mode="json"))
        except (httpx.HTTPError, httpx.InvalidURL, ValueError) as exc:
            raise T.UsageError(f"--server: cannot reach {base}: {_one_line(exc)}") from None
        return _follow(c, r, base, bar)
    finally:
        c.close()


def _follow(c, r, base: str, bar: T.Bar) -> dict:
    """Follow the submitted job ``r`` to its end (its token kept for a Ctrl-C cancel)."""
    import httpx

    body = _json_of(r, base)
    if r.status_code >= 400:
        raise T.UsageError(f"--server: HTTP {r.status_code}: {_detail(body, r)}")
    jid, token = body.get("id"), body.get("token")
    if not isinstance(jid, str):
        raise T.UsageError(f"--server: {base} is no crackscope server (its answer "
                           "holds no job id)")
    if token:
        c.headers["X-Crackscope-Token"] = token
    try:
        while True:
            v = _json_of(c.get(f"/api/jobs/{jid}"), base)
            show(bar, v)
            if v["status"] not in ("queued", "running"):
                break
            time.sleep(0.5)
    except KeyboardInterrupt:
        c.delete(f"/api/jobs/{jid}")
        raise
    except httpx.HTTPError as exc:
        raise T.UsageError(f"--server: lost {base}: {_one_line(exc)}") from None
    v["executor"] = {"kind": "server", "url": base}
    return v


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return (text[0] if text else type(exc).__name__)[:200]


def _json_of(r, base: str) -> dict:
    """The answer's JSON object; a one-line UsageError when the server sent something
    else (an HTML page: another program answers at that address)."""
    try:
        body = r.json()
    except ValueError:
        kind = r.headers.get("content-type", "no content type").split(";")[0]
        raise T.UsageError(f"--server: {base} answered HTTP {r.status_code} with {kind}, "
                           "not JSON: is it a crackscope server?") from None
    if not isinstance(body, dict):
        raise T.UsageError(f"--server: {base} answered JSON that is no crackscope reply")
    return body


def _detail(body: dict, r) -> str:
    d = body.get("detail")
    if isinstance(d, list) and d and isinstance(d[0], dict):
        e = d[0]
        return f"{'.'.join(map(str, e.get('loc', [])))}: {e.get('msg')}"[:300]
    return str(d)[:300] if d is not None else f"HTTP {r.status_code}"
