"""Request limits of the web app: a body-size cap enforced while the body streams in, and
422 replies that never echo more than a short excerpt of the input (nor a non-finite
number, which strict JSON cannot hold)."""

from __future__ import annotations

import math

from fastapi import Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

#: Characters of a rejected input a 422 reply may quote.
EXCERPT_CHARS = 200


class BodyLimit:
    """ASGI middleware: 413 for an HTTP request whose body is over ``max_bytes``, judged by
    its Content-Length before anything is read, else by counting the bytes as they
    arrive (a chunked body stops being read at the limit)."""

    def __init__(self, app, max_bytes: int):
        self.app, self.max_bytes = app, max_bytes

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        length = dict(scope.get("headers") or ()).get(b"content-length")
        if length is not None:
            try:
                too_big = int(length) > self.max_bytes
            except ValueError:
                too_big = False
            if too_big:
                return await self._refuse(send)
        seen, started, refused = 0, False, False

        async def counting_receive():
            nonlocal seen, refused
            if refused:
                return {"type": "http.disconnect"}
            message = await receive()
            if message["type"] == "http.request":
                seen += len(message.get("body", b""))
                if seen > self.max_bytes:
                    # answer now and tell the app the client left: it stops reading
                    refused = True
                    if not started:
                        await self._refuse(send)
                    return {"type": "http.disconnect"}
            return message

        async def guarded_send(message):
            nonlocal started
            if refused:
                return  # the 413 went out already
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        await self.app(scope, counting_receive, guarded_send)

    async def _refuse(self, send):
        response = JSONResponse(
            {"detail": f"request body over the limit of {self.max_bytes} bytes "
                       "(CRACKSCOPE_MAX_BODY_BYTES)"},
            status_code=413, headers={"Connection": "close"})
        await response({"type": "http"}, _no_body, send)


async def _no_body():
    return {"type": "http.disconnect"}


def excerpt(value, limit: int = EXCERPT_CHARS):
    """A JSON-safe, short stand-in for a rejected input."""
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)  # 'nan', 'inf': strict JSON has no such numbers
    if isinstance(value, (bool, int, float)) or value is None:
        return value
    text = value if isinstance(value, str) else repr(value)
    return text if len(text) <= limit else text[:limit] + f"... ({len(text)} characters)"


async def validation_error(request: Request, exc: RequestValidationError) -> JSONResponse:
    """FastAPI's 422 shape (``detail[].loc`` names the field), with short inputs."""
    detail = []
    for err in exc.errors():
        err = dict(err)
        if "input" in err:
            err["input"] = excerpt(err["input"])
        if err.get("ctx"):
            err["ctx"] = {k: excerpt(v if isinstance(v, (int, float, str)) else str(v))
                          for k, v in err["ctx"].items()}
        detail.append(err)
    return JSONResponse({"detail": jsonable_encoder(detail)}, status_code=422)

