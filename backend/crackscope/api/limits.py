"""Request limits of the web app: a body-size cap enforced while the body streams in,
422 replies that never echo more than a short excerpt of the input (nor a non-finite
number, which strict JSON cannot hold), the Host check against DNS rebinding, the
page's security headers, and a per-address rate of job changes."""

from __future__ import annotations

import ipaddress
import math
import threading
import time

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
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")  # lone surrogates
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



# -- who may be served: the Host a request names ----------------------------------------
def _host_name(value: str) -> str:
    """A Host header without its port, lower case (``[::1]:8000`` -> ``::1``)."""
    value = value.strip().lower()
    if value.startswith("["):
        return value[1:value.find("]")] if "]" in value else value
    return value.rsplit(":", 1)[0] if value.count(":") == 1 else value


def is_loopback_name(name: str) -> bool:
    if name == "localhost" or name.endswith(".localhost"):
        return True
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        return False


def _matches(name: str, pattern: str) -> bool:
    pattern = pattern.lower()
    if pattern == "*":
        return True
    if pattern.startswith("*."):
        return name.endswith(pattern[1:])
    return name == _host_name(pattern)


class HostCheck:
    """ASGI middleware against DNS rebinding, on every route (HTTP and WebSocket): a
    connection that arrived on a loopback address must name a loopback host (``localhost``,
    ``*.localhost``, ``127.0.0.1``, ``[::1]``) or one of ``trusted``; with ``trusted``
    given, every connection must name one of those (or a loopback host on loopback).
    A server bound to 0.0.0.0 thus serves its LAN address to a classroom, and still
    refuses ``Host: evil.example`` on its loopback side."""

    def __init__(self, app, trusted: list[str] | None = None):
        self.app, self.trusted = app, list(trusted or [])

    def allowed(self, scope) -> bool:
        server = scope.get("server") or ("", 0)
        on_loopback = is_loopback_name(str(server[0]))
        if not on_loopback and not self.trusted:
            return True
        host = dict(scope.get("headers") or ()).get(b"host", b"").decode("latin-1")
        name = _host_name(host)
        if on_loopback and is_loopback_name(name):
            return True
        return any(_matches(name, t) for t in self.trusted)

    async def __call__(self, scope, receive, send):
        if scope["type"] not in ("http", "websocket") or self.allowed(scope):
            return await self.app(scope, receive, send)
        if scope["type"] == "websocket":
            return await send({"type": "websocket.close", "code": 1008})
        response = JSONResponse(
            {"detail": "this server does not serve that Host name: it answers loopback "
                       "names on loopback, and the names in CRACKSCOPE_TRUSTED_HOSTS"},
            status_code=400)
        await response(scope, receive, send)


# -- the page's security headers --------------------------------------------------------
#: Plotly draws with inline styles; everything else comes from this server.
CSP = ("default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; "
       "img-src 'self' data: blob:; font-src 'self' data:; connect-src 'self'; "
       "worker-src 'self' blob:; object-src 'none'; base-uri 'none'; form-action 'self'; "
       "frame-ancestors 'none'")
SECURITY_HEADERS = [(b"content-security-policy", CSP.encode()),
                    (b"x-content-type-options", b"nosniff"),
                    (b"x-frame-options", b"DENY"),
                    (b"referrer-policy", b"no-referrer")]


class SecurityHeaders:
    """ASGI middleware: the headers above on every HTTP response."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)

        async def with_headers(message):
            if message["type"] == "http.response.start":
                have = {k.lower() for k, _ in message.get("headers", [])}
                extra = [(k, v) for k, v in SECURITY_HEADERS if k not in have]
                message = {**message, "headers": [*message.get("headers", []), *extra]}
            await send(message)

        await self.app(scope, receive, with_headers)


# -- how often one address may change jobs ----------------------------------------------
class RateLimit:
    """A token bucket per key: ``rate`` requests a second, ``burst`` at once; at most
    ``max_keys`` buckets are kept (the fullest, which carry no debt, go first)."""

    def __init__(self, rate: float, burst: int, max_keys: int = 4096):
        self.rate, self.burst, self.max_keys = rate, burst, max_keys
        self._buckets: dict[str, tuple[float, float]] = {}  # key -> (tokens, when)
        self._lock = threading.Lock()

    def take(self, key: str) -> float | None:
        """None if the request may go ahead, else the seconds until it may."""
        now = time.monotonic()
        with self._lock:
            tokens, when = self._buckets.get(key, (float(self.burst), now))
            tokens = min(float(self.burst), tokens + (now - when) * self.rate)
            if tokens < 1.0:
                self._buckets[key] = (tokens, now)
                return (1.0 - tokens) / self.rate
            self._buckets[key] = (tokens - 1.0, now)
            if len(self._buckets) > self.max_keys:
                self._evict(now)
            return None

    def _evict(self, now: float) -> None:
        full = sorted(self._buckets, key=lambda k: -(self._buckets[k][0] +
                                                     (now - self._buckets[k][1]) * self.rate))
        for key in full[:len(self._buckets) - self.max_keys]:
            del self._buckets[key]
