"""create_app(): the FastAPI app serving the live explorer, its API and its front end."""

from __future__ import annotations

import asyncio
import logging
import sqlite3
import threading
import time
from contextlib import asynccontextmanager
from pathlib import Path

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, JSONResponse
from fastapi.staticfiles import StaticFiles

from .. import __version__
from ..sweeps.service import JobService
from . import client
from .apidocs import add_docs
from .limits import BodyLimit, HostCheck, RateLimit, SecurityHeaders, validation_error
from .priority import yield_to_browsers
from .routes import health, jobs, live, scenes, steady
from .settings import Settings, get_settings
from .waiting import WaitingLine

log = logging.getLogger("crackscope.api")


def plotly_js_path() -> Path:
    """plotly.min.js as shipped inside the installed plotly package (no CDN)."""
    import plotly

    return Path(plotly.__file__).resolve().parent / "package_data" / "plotly.min.js"


@asynccontextmanager
async def lifespan(app: FastAPI):
    settings: Settings = app.state.settings
    said = logging.getLogger("uvicorn.error")  # the server's own log, where its start is told
    where = f"http://{settings.host}:{settings.port}/"
    if settings.warmup:
        warming = threading.Thread(target=_warm_up, args=(said, where, settings.session_nice),
                                   daemon=True, name="crackscope-warm-up")
        warming.start()  # compile or load the cached kernels once
        if not settings.serve_while_warming:
            await asyncio.to_thread(warming.join)
    else:
        said.info(yield_to_browsers(settings.session_nice))
    app.state.jobs = service = JobService(settings)
    await service.start()
    if service.token_key is not None:
        app.state.tokens.key = service.token_key
    said.info("crackscope explorer %s on %s (API docs at /docs)",
              "answering" if settings.serve_while_warming else "ready", where)
    try:
        yield
    finally:
        for s in list(app.state.live.sessions):
            s.close()
        await service.stop()


WARMING_NOTE_EVERY_S = 30.0


def _warm_up(said: logging.Logger, where: str, session_nice: int) -> None:
    """Compile or load the kernels at the server's full priority, then yield the CPU."""
    from ..live import warm_up

    t0 = time.monotonic()
    done = threading.Event()
    threading.Thread(target=_tell_while_warming, args=(said, done, t0), daemon=True,
                     name="crackscope-warm-up-note").start()
    try:
        warm_up()
    finally:
        done.set()
    said.info("crackscope kernels ready (%.1f s): live runs on %s start at once",
              time.monotonic() - t0, where)
    said.info(yield_to_browsers(session_nice))


def _tell_while_warming(said: logging.Logger, done: threading.Event, t0: float) -> None:
    while not done.wait(WARMING_NOTE_EVERY_S):
        said.info("crackscope kernels still compiling (%.0f s so far; only on a first start "
                  "after installing): pages answer meanwhile, live runs start once they are ready",
                  time.monotonic() - t0)


async def database_error(request: Request, exc: sqlite3.Error) -> JSONResponse:
    """A store that fails (corrupt, full, locked) is a 503 naming it, in one log line."""
    svc = request.app.state.jobs
    where = svc.db_path if svc is not None else "the job store"
    log.error("the database %s failed: %s: %s", where, type(exc).__name__, exc)
    return JSONResponse({"detail": f"the database {where} is unusable: {exc}"},
                        status_code=503, headers={"Retry-After": "30"})


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or get_settings()
    from .presenters import Presenters
    from .share import ShareHub
    from .slots import LiveSlots

    app = FastAPI(title="crackscope", version=__version__, lifespan=lifespan,
                  docs_url=None, redoc_url=None,  # apidocs: Swagger UI from local files
                  description="Live explorer of crack propagation in a visco-elastic lattice "
                              "(Aoyanagi & Okumura). WebSocket protocol: `/ws/live`, "
                              "see `crackscope.api.schemas`.")
    app.state.settings = settings
    app.add_middleware(BodyLimit, max_bytes=settings.max_body_bytes)
    app.add_middleware(SecurityHeaders)
    app.add_middleware(HostCheck, trusted=settings.trusted_hosts)  # outermost: every route
    app.add_exception_handler(RequestValidationError, validation_error)
    app.add_exception_handler(sqlite3.Error, database_error)
    app.state.tokens = client.Tokens()  # its key: the job store's, once the lifespan opens it
    app.state.job_writes = RateLimit(settings.job_writes_per_s, settings.job_writes_burst)
    app.state.live = LiveSlots(settings.max_live, settings.max_live_per_client,
                               settings.presenter_slots)
    app.state.shares = ShareHub(
        max_shares=settings.max_shares, max_viewers=settings.max_viewers,
        per_address=settings.max_shares_per_address,
        viewers_per_address=settings.max_viewers_per_address, max_sizes=settings.max_view_sizes)
    app.state.waiting = WaitingLine(settings.live_waiting, app.state.live)
    app.state.presenters = Presenters(settings.share_grace_s, settings.host)
    app.state.jobs = None  # the lifespan's JobService
    app.dependency_overrides[get_settings] = lambda: settings
    app.dependency_overrides[jobs.get_jobs] = lambda: app.state.jobs
    app.include_router(health.router)
    app.include_router(live.router)
    app.include_router(jobs.router)
    app.include_router(scenes.router)
    app.include_router(steady.router)

    @app.middleware("http")
    async def client_cookie(request: Request, call_next):
        """The page gives each browser an owner token (its jobs are its own)."""
        response = await call_next(request)
        if (request.url.path in ("/", "/index.html")
                and app.state.tokens.token(request) is None):
            client.set_token_cookie(response, app.state.tokens.issue())
        return response

    if not add_docs(app):
        log.info("no swagger-ui-bundle package: /docs is off (/openapi.json is served)")
    plotly_js = plotly_js_path()

    @app.get("/vendor/plotly.min.js", include_in_schema=False)
    async def plotly_min_js() -> FileResponse:
        return FileResponse(plotly_js, media_type="text/javascript",
                            headers={"Cache-Control": "public, max-age=86400"})

    front = Path(settings.frontend_dir)
    if front.is_dir():
        app.mount("/", StaticFiles(directory=front, html=True), name="frontend")
    else:
        log.warning("front end not found at %s; serving the API only", front)
    return app
