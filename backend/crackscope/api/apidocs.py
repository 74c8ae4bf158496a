"""``/docs``: Swagger UI served by this server from the ``swagger-ui-bundle`` package (no
CDN: it works offline, in a classroom, and under the page's Content-Security-Policy, which
forbids inline scripts).  Without that package ``/docs`` is off; ``/openapi.json`` stays."""

from __future__ import annotations

from pathlib import Path

from fastapi import FastAPI
from fastapi.responses import HTMLResponse, Response
from fastapi.staticfiles import StaticFiles

PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>crackscope API</title>
<link rel="stylesheet" href="/vendor/swagger-ui/swagger-ui.css"></head>
<body><div id="swagger-ui"></div>
<script src="/vendor/swagger-ui/swagger-ui-bundle.js"></script>
<script src="/vendor/swagger-init.js"></script></body></html>
"""
INIT = "window.ui = SwaggerUIBundle({url: '/openapi.json', dom_id: '#swagger-ui'});\n"


def swagger_ui_files() -> Path | None:
    try:
        from swagger_ui_bundle import swagger_ui_path
    except ImportError:
        return None
    path = Path(str(swagger_ui_path))
    return path if (path / "swagger-ui-bundle.js").is_file() else None


def add_docs(app: FastAPI) -> bool:
    """Serve ``/docs`` from the local files; False (and no ``/docs``) without them."""
    files = swagger_ui_files()
    if files is None:
        return False
    app.mount("/vendor/swagger-ui", StaticFiles(directory=files), name="swagger-ui")

    @app.get("/docs", include_in_schema=False)
    async def docs() -> HTMLResponse:
        return HTMLResponse(PAGE)

    @app.get("/vendor/swagger-init.js", include_in_schema=False)
    async def swagger_init() -> Response:
        return Response(INIT, media_type="text/javascript")

    return True
