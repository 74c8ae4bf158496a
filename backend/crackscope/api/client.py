"""Who is asking: a browser's client id, from the ``X-Crackscope-Client`` header or the
``crackscope_client`` cookie (set on the first page load), and the secret token that
owns jobs.

The id only separates one client's live sessions from another's; an id that is missing
or malformed is ``None``.  Jobs belong to a :class:`Tokens` token, which only the server
issues: the page's cookie (HttpOnly, SameSite=Strict) holds one, and a submission without
one gets its own (``X-Crackscope-Token`` carries it back).
"""

from __future__ import annotations

import base64
import hashlib
import hmac
import re
import secrets

from starlette.requests import HTTPConnection

COOKIE = "crackscope_client"
HEADER = "X-Crackscope-Client"
TOKEN_HEADER = "X-Crackscope-Token"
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


class Tokens:
    """Owner tokens: a random nonce and its HMAC under the server's key (kept in the job
    store, so that a restart, or another server on the same store, knows them).  A token
    is unguessable and cannot be minted by a client; ``owner`` is its hash, the name the
    store keeps (never the token itself)."""

    NONCE_BYTES = 16

    def __init__(self, key: bytes | None = None):
        self.key = key or secrets.token_bytes(32)

    def _sign(self, nonce: str) -> str:
        mac = hmac.new(self.key, nonce.encode(), hashlib.sha256).digest()[:16]
        return base64.urlsafe_b64encode(mac).decode().rstrip("=")

    def issue(self) -> str:
        nonce = secrets.token_urlsafe(self.NONCE_BYTES)
        return nonce + self._sign(nonce)

    def check(self, token: str | None) -> str | None:
        """The token if this server issued it, else None."""
        if not token or len(token) != 44 or valid(token) is None:
            return None
        nonce, mac = token[:22], token[22:]
        return token if hmac.compare_digest(mac, self._sign(nonce)) else None

    def token(self, conn: HTTPConnection) -> str | None:
        """The request's issued token: the header's, else the cookie's."""
        return self.check(conn.headers.get(TOKEN_HEADER)) or self.check(conn.cookies.get(COOKIE))

    @staticmethod
    def owner(token: str) -> str:
        return hashlib.sha256(token.encode()).hexdigest()[:32]


def set_token_cookie(response, token: str) -> None:
    """The browser's owner token: sent back only to this server, never to scripts."""
    response.set_cookie(COOKIE, token, max_age=COOKIE_MAX_AGE, samesite="strict",
                        httponly=True, path="/")
