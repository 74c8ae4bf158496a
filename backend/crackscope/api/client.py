"""Who is asking: a browser's client id, from the ``X-Crackscope-Client`` header or the
``crackscope_client`` cookie (set on the first page load).

The id only separates one browser's jobs from another's on a shared server (a browser
cancels only its own); it is not authentication.  An id that is missing or malformed
is ``None``.
"""

from __future__ import annotations

import re
import secrets

from starlette.requests import HTTPConnection

COOKIE = "crackscope_client"
HEADER = "X-Crackscope-Client"
COOKIE_MAX_AGE = 365 * 24 * 3600
_ID = re.compile(r"[A-Za-z0-9_-]{8,64}")


def valid(value: str | None) -> str | None:
    return value if value is not None and _ID.fullmatch(value) else None


def client_id(conn: HTTPConnection) -> str | None:
    """The header's id, else the cookie's (HTTP requests and WebSockets alike)."""
    return valid(conn.headers.get(HEADER)) or valid(conn.cookies.get(COOKIE))


def limit_key(conn: HTTPConnection) -> str:
    """Whom the per-client limits count against: the client id, else the peer's address."""
    cid = client_id(conn)
    if cid is not None:
        return "id:" + cid
    return "ip:" + (conn.client.host if conn.client else "unknown")


def address_key(conn: HTTPConnection) -> str:
    """Whom the live side's caps count against: the peer's address (an id is free to
    mint, an address is not)."""
    return "ip:" + (conn.client.host if conn.client else "unknown")


def new_client_id() -> str:
    return secrets.token_urlsafe(16)
