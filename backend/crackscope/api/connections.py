"""One cap on the server's connections, HTTP and WebSocket alike, enforced when a
connection is accepted, with a share per client address; and a deadline on request
headers (a WebSocket handshake is a request too), so that connections whose headers never
finish are closed instead of holding places.

uvicorn's ``limit_concurrency`` answers 503 to a *request* once ``max_connections``
connections or request tasks are open, but it counts upgraded WebSockets without ever
refusing one, and it has no deadline on headers: 512 idle WebSockets or 512 unfinished
requests kept every other client at 503.  Here uvicorn's HTTP protocol (httptools) is
subclassed: a connection over the cap, or over its address's share, is answered 503 and
closed before anything of it is parsed; the count follows the transport through its
upgrade to a WebSocket (``wsprotocol``) until it is lost.
"""

from __future__ import annotations

import asyncio
import logging
from collections import Counter

from uvicorn.protocols.http.httptools_impl import HttpToolsProtocol

log = logging.getLogger("crackscope.connections")

REFUSED = (b"HTTP/1.1 503 Service Unavailable\r\ncontent-type: text/plain; charset=utf-8\r\n"
           b"connection: close\r\ncontent-length: %d\r\n\r\n%s")


class ConnectionGuard:
    """Open connections, in all and by client address; ``admit`` refuses over the caps."""

    def __init__(self, max_open: int, per_address: int):
        self.max_open, self.per_address = max_open, per_address
        self._open: dict[int, str] = {}  # id(transport) -> its address
        self._by_address: Counter = Counter()
        self.refused = 0

    def admit(self, transport: asyncio.BaseTransport) -> str | None:
        """Count the connection in; None, or why it is refused."""
        peer = transport.get_extra_info("peername")
        address = peer[0] if isinstance(peer, tuple) and peer else "unknown"
        if len(self._open) >= self.max_open:
            why = f"the server has its {self.max_open} connections (CRACKSCOPE_MAX_CONNECTIONS)"
        elif self._by_address[address] >= self.per_address:
            why = (f"this address has {self.per_address} connections open "
                   "(CRACKSCOPE_MAX_CONNECTIONS_PER_ADDRESS)")
        else:
            self._open[id(transport)] = address
            self._by_address[address] += 1
            return None
        self.refused += 1
        return why

    def release(self, transport: asyncio.BaseTransport) -> None:
        address = self._open.pop(id(transport), None)
        if address is not None:
            self._by_address[address] -= 1
            if not self._by_address[address]:
                del self._by_address[address]

    @property
    def open(self) -> int:
        return len(self._open)

    def figures(self) -> dict:
        return {"open": self.open, "max": self.max_open, "per_address": self.per_address,
                "addresses": len(self._by_address), "refused": self.refused}


class GuardedHttpProtocol(HttpToolsProtocol):
    """uvicorn's httptools protocol, counted by ``guard`` and with a header deadline."""

    guard: ConnectionGuard
    header_timeout_s: float

    def connection_made(self, transport) -> None:
        why = self.guard.admit(transport)
        if why is not None:
            body = why.encode()
            transport.write(REFUSED % (len(body), body))
            transport.close()
            self.transport = None  # type: ignore[assignment]
            return
        super().connection_made(transport)
        self._headers_due = None
        self._expect_headers()

    def _expect_headers(self) -> None:
        if self._headers_due is None:
            self._headers_due = self.loop.call_later(self.header_timeout_s, self._headers_late)

    def _headers_late(self) -> None:
        self._headers_due = None
        if self.transport is not None and not self.transport.is_closing():
            log.info("%s: request headers not complete within %.0f s: closed",
                     self.client[0] if self.client else "?", self.header_timeout_s)
            self.transport.close()

    def _headers_in(self) -> None:
        if self._headers_due is not None:
            self._headers_due.cancel()
            self._headers_due = None

    def data_received(self, data: bytes) -> None:
        if self.transport is None:  # refused at accept
            return
        super().data_received(data)

    def on_message_begin(self) -> None:
        self._expect_headers()
        super().on_message_begin()

    def on_headers_complete(self) -> None:
        self._headers_in()
        super().on_headers_complete()

    def on_response_complete(self) -> None:
        super().on_response_complete()
        if self.transport is not None and not self.transport.is_closing():
            self._expect_headers()  # the next request (or keep-alive's own end)

    def connection_lost(self, exc) -> None:
        if self.transport is None:  # refused at accept: nothing of it was set up
            return
        self._headers_in()
        self.guard.release(self.transport)
        super().connection_lost(exc)


def guarded_protocols(settings, ws_base) -> tuple[type, type, ConnectionGuard]:
    """HTTP and WebSocket protocol classes sharing one new guard (one per server)."""
    guard = ConnectionGuard(settings.max_connections,
                            min(settings.max_connections_per_address, settings.max_connections))
    http = type("CrackscopeHttpProtocol", (GuardedHttpProtocol,),
                {"guard": guard, "header_timeout_s": settings.header_timeout_s})
    ws = type("CrackscopeWebSocketProtocol", (ws_base,), {"guard": guard})
    return http, ws, guard
