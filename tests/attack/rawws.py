"""Raw-socket WebSocket clients for the attack suite: a handshake and masked frames written
by hand, so a client can stop reading, flood, leave a handshake unfinished, come from
another loopback address (127.0.0.2, ...) and reset its connection (SO_LINGER 0)."""

from __future__ import annotations

import base64
import os
import socket
import struct
import time

TEXT, BINARY = 0x1, 0x2


def frame(payload: bytes, opcode: int = TEXT) -> bytes:
    """One client frame (masked with a zero key, so the payload goes as it is)."""
    n = len(payload)
    if n < 126:
        head = bytes([0x80 | opcode, 0x80 | n])
    elif n < 1 << 16:
        head = bytes([0x80 | opcode, 0x80 | 126]) + struct.pack("!H", n)
    else:
        head = bytes([0x80 | opcode, 0x80 | 127]) + struct.pack("!Q", n)
    return head + b"\x00\x00\x00\x00" + payload


#: Messages the server answers with a message of its own (each costs it an outbox place).
ANSWERED = [frame(b""), frame(b'{"type":"ping"}'), frame(b"\x00\x01", BINARY),
            frame(b"{not json")]


def request(port: int, path: str = "/ws/live", host: str = "127.0.0.1") -> bytes:
    key = base64.b64encode(os.urandom(16)).decode()
    return (f"GET {path} HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n"
            f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\n"
            "Sec-WebSocket-Version: 13\r\n\r\n").encode()


def open_socket(port: int, source: str = "127.0.0.1", timeout: float = 10.0) -> socket.socket:
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)  # a small window: stalls soon
    s.bind((source, 0))
    s.settimeout(timeout)
    s.connect(("127.0.0.1", port))
    return s


def upgrade(port: int, path: str = "/ws/live", source: str = "127.0.0.1",
            timeout: float = 10.0) -> tuple[socket.socket, bytes]:
    """A socket past the handshake, and the status line the server answered."""
    s = open_socket(port, source, timeout)
    s.sendall(request(port, path))
    head = b""
    while b"\r\n\r\n" not in head:
        chunk = s.recv(1)
        if not chunk:
            break
        head += chunk
    return s, head.split(b"\r\n", 1)[0]


def flood_until_stalled(s: socket.socket, blob: bytes, stall_s: float = 1.0,
                        limit_bytes: int = 64 << 20) -> int:
    """Write ``blob`` again and again, reading nothing, until a write has made no
    progress for ``stall_s`` (the server stopped reading) or the server closed; bytes
    written."""
    s.setblocking(False)
    sent, last = 0, time.monotonic()
    while sent < limit_bytes and time.monotonic() - last < stall_s:
        try:
            n = s.send(blob)
        except BlockingIOError:
            time.sleep(0.01)
            continue
        except OSError:
            break
        sent += n
        last = time.monotonic()
    return sent


def reset(s: socket.socket) -> None:
    """End the connection with a TCP reset (SO_LINGER 0), as a crashed client does."""
    s.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    s.close()
