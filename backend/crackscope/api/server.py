"""serve(host, port): run the explorer under uvicorn (``crackscope serve``)."""

from __future__ import annotations

import uvicorn

from .app import create_app
from .connections import guarded_protocols
from .settings import get_settings
from .wsprotocol import BoundedWebSocketProtocol


#: The largest WebSocket message a client may send (a control message is under 2 KiB);
#: larger ones close the connection with 1009.  A connection holds at most one socket
#: read of raw bytes, a few parsed messages and one message being assembled
#: (``wsprotocol``): the bound of docs/limits.md.
WS_MAX_SIZE = 64 * 1024


def uvicorn_options(settings, app) -> dict:
    """The uvicorn settings that bound what clients can make the server hold; ``app``
    gets the server's ``ConnectionGuard`` (``app.state.connections``, shown by health)."""
    http, ws, app.state.connections = guarded_protocols(settings, BoundedWebSocketProtocol)
    return {"http": http, "ws": ws, "ws_max_size": WS_MAX_SIZE,
            "ws_per_message_deflate": False,  # frames: compressing each one per viewer cost
            # more CPU than its bytes (measured: benchmarks/bench_share.py)
            # the guard caps connections at accept; uvicorn's own check stays behind it
            # for request tasks (one over the cap, so that it never refuses first)
            "limit_concurrency": settings.max_connections + 1}


def serve(host: str | None = None, port: int | None = None, **settings_changes) -> None:
    base = get_settings()
    changes = {k: v for k, v in {"host": host, "port": port, **settings_changes}.items()
               if v is not None}
    settings = base.model_copy(update={"serve_while_warming": True, **changes})
    app = create_app(settings)
    print(f"crackscope explorer starting on http://{settings.host}:{settings.port}/ "
          "(pages open at once; the first start after installing compiles the kernels, up to "
          "a few minutes, and the log says when they are ready)", flush=True)
    uvicorn.run(app, host=settings.host, port=settings.port, log_level="info",
                **uvicorn_options(settings, app))


if __name__ == "__main__":
    serve()
