"""``crackscope serve``: the web explorer under uvicorn."""

from __future__ import annotations

import errno
import socket

from . import toolkit as T


def parser(name: str = "serve") -> T.Parser:
    ap = T.Parser("serve", "Serve the web explorer, the jobs API and its docs (/docs).")
    ap.add_argument("--host", default=None,
                    help="address to listen on (default: CRACKSCOPE_HOST, else 127.0.0.1)")
    ap.add_argument("--port", type=T.count, default=None,
                    help="port to listen on, 1..65535 (default: CRACKSCOPE_PORT, else 8000)")
    return ap


def check_free(host: str, port: int) -> None:
    """Refuse, in one line, an address we cannot listen on (a busy port above all)."""
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise T.UsageError(f"--host: cannot resolve {host!r}: {exc.strerror}") from None
    family, kind, proto, _, addr = infos[0]
    with socket.socket(family, kind, proto) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind(addr)
        except OSError as exc:
            busy = "is in use" if exc.errno == errno.EADDRINUSE else f"cannot be used ({exc.strerror})"
            raise T.UsageError(f"--port: {host}:{port} {busy}") from None


def main(args) -> int:
    if args.port is not None and args.port > 65535:
        raise T.UsageError(f"--port: must be in 1..65535, got {args.port}")
    from ..settings import get_settings

    settings = get_settings()
    host = args.host or settings.host
    port = args.port or settings.port
    check_free(host, port)
    from ..api.server import serve

    serve(host, port)
    return 0
