"""uvicorn's sans-I/O WebSocket protocol with its input bounded in messages, not bytes.

uvicorn parses every complete message of a socket read (up to 256 KB) into its
unbounded asyncio queue before it stops reading; a read of 6-byte empty messages
became some 40,000 queued dicts, about 4 MiB of server memory per connection that
floods without reading.  Here a read is held as raw bytes and parsed ``FEED`` bytes at
a time, only while fewer than ``QUEUED`` messages wait for the handler, so a
connection holds at most one read of raw bytes, ``QUEUED`` messages plus those of one
``FEED`` slice, and one message being assembled (docs/limits.md).
"""

from __future__ import annotations

from uvicorn.protocols.websockets.websockets_sansio_impl import WebSocketsSansIOProtocol

QUEUED = 8     # messages waiting for the handler before parsing stops
FEED = 2048    # bytes parsed at a time: at most FEED / 6 messages


class BoundedWebSocketProtocol(WebSocketsSansIOProtocol):
    guard = None  # the server's ConnectionGuard (``connections.guarded_protocols``)

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._held = bytearray()

    def data_received(self, data: bytes) -> None:
        self._held += data
        self._feed()

    def _feed(self) -> None:
        while self._held and not self.transport.is_closing():
            if self.queue.qsize() >= QUEUED and not self.close_sent:
                if not self.read_paused:
                    self.read_paused = True
                    self.transport.pause_reading()
                return
            chunk = bytes(self._held[:FEED])
            del self._held[:FEED]
            super().data_received(chunk)  # after its close, messages are dropped unqueued
        self._held.clear()  # nothing held once fed, or the connection is closing

    def connection_lost(self, exc) -> None:
        if self.guard is not None:
            self.guard.release(self.transport)  # counted in when its HTTP side was accepted
        super().connection_lost(exc)

    async def receive(self):
        message = await self.queue.get()
        if self._held:
            self._feed()
        if self.read_paused and self.queue.empty() and not self._held:
            self.read_paused = False
            self.transport.resume_reading()
        return message
