"""serve(host, port): run the explorer under uvicorn (``crackscope serve``)."""

from __future__ import annotations

import uvicorn

from .app import create_app
from .settings import get_settings


def serve(host: str | None = None, port: int | None = None, **settings_changes) -> None:
    base = get_settings()
    changes = {k: v for k, v in {"host": host, "port": port, **settings_changes}.items()
               if v is not None}
    settings = base.model_copy(update=changes)
    app = create_app(settings)
    print(f"crackscope explorer on http://{settings.host}:{settings.port}/ "
          f"(API docs at /docs)", flush=True)
    uvicorn.run(app, host=settings.host, port=settings.port, log_level="info",
                ws_max_size=1 << 20, ws_per_message_deflate=False)  # frames: compressing
    # each one per viewer cost more CPU than its bytes (measured: benchmarks/bench_share.py)


if __name__ == "__main__":
    serve()
