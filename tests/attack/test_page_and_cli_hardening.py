"""Attack (low): a page without security headers, /docs from a CDN, /api/health telling
host:pid; and the CLI's outputs onto devices, FIFOs and symlinks, and its bad input."""

from __future__ import annotations

import os
import re
import socket
import stat
import subprocess
import sys
import threading
from http.server import BaseHTTPRequestHandler, HTTPServer

import httpx
import pytest
from attackhelpers import VENV_BIN, running

#: attack tests run apart from the default suite (pytest -m slow)
pytestmark = pytest.mark.slow

CLI = [str(VENV_BIN / "crackscope")]
TINY_RUN = ["--L", "20", "--W", "80", "--a0", "20", "--accuracy", "preview"]


def test_page_headers_offline_docs_and_a_health_without_host_or_pid(tmp_path):
    with running(tmp_path) as srv:
        page = httpx.get(srv.url + "/")
        csp = page.headers["content-security-policy"]
        assert "frame-ancestors 'none'" in csp and "script-src 'self'" in csp
        assert "unsafe-eval" not in csp and "'unsafe-inline'" not in csp.split("script-src")[1].split(";")[0]
        assert page.headers["x-content-type-options"] == "nosniff"
        assert page.headers["x-frame-options"] == "DENY"
        assert page.headers["referrer-policy"] == "no-referrer"
        assert httpx.get(srv.url + "/api/health").headers["x-content-type-options"] == "nosniff"
        docs = httpx.get(srv.url + "/docs")
        assert docs.status_code == 200 and "<script>" not in docs.text  # no inline script
        assert not re.search(r"https?://", docs.text), "/docs loads something from afar"
        for src in re.findall(r'(?:src|href)="([^"]+)"', docs.text):
            assert httpx.get(srv.url + src).status_code == 200, src
        assert httpx.get(srv.url + "/openapi.json").status_code == 200
        health = httpx.get(srv.url + "/api/health").text
        assert socket.gethostname() not in health and str(srv.proc.pid) not in health


def cli(*args, stdout=subprocess.PIPE) -> subprocess.CompletedProcess:
    return subprocess.run([*CLI, *args], stdout=stdout, stderr=subprocess.PIPE, text=True,
                          timeout=300)


def one_line_error(r: subprocess.CompletedProcess, *words) -> str:
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr[-2000:]
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def full_device(tmp_path) -> str:
    """A device that is always full: a private one where this test may make one (as root,
    a version that renames over devices must not replace the machine's /dev/full)."""
    private = tmp_path / "full"
    try:
        os.mknod(private, 0o666 | stat.S_IFCHR, os.makedev(1, 7))
        return str(private)
    except OSError:
        return "/dev/full"  # unprivileged: nothing can rename over it


def test_history_onto_a_device_a_fifo_and_a_symlink(tmp_path):
    full = full_device(tmp_path)
    r = cli("run", *TINY_RUN, "--history", full)
    one_line_error(r, full, "No space left")
    assert stat.S_ISCHR(os.stat(full).st_mode)  # still the device
    target = tmp_path / "real.csv"
    target.write_text("old")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    assert cli("run", *TINY_RUN, "--history", str(link)).returncode == 0
    assert link.is_symlink() and target.read_text() != "old"  # the target got the history
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(fifo).read()), daemon=True)
    reader.start()
    assert cli("run", *TINY_RUN, "--history", str(fifo)).returncode == 0
    reader.join(30)
    assert fifo.is_fifo() and got and len(got[0]) > 10  # written through, still a FIFO


def test_cli_errors_are_one_line(tmp_path):
    with open(full_device(tmp_path), "w") as full:
        r = cli("run", *TINY_RUN, "--json", stdout=full)
    one_line_error(r, "cannot write the output")
    sweep = ["sweep", "--eps0", "0.4,0.5", "--L", "20", "--W", "80", "--a0", "20",
             "--accuracy", "preview", "--out", str(tmp_path / "out")]
    one_line_error(cli(*sweep, "--server", "http://[::1"), "--server")
    journal = "/dev/null-journal"
    existed = os.path.exists(journal)
    try:
        one_line_error(cli(*sweep, "--db", "/dev/null"), "--db", "not a regular file")
        assert os.path.exists(journal) == existed
    finally:
        if not existed and os.path.exists(journal):
            os.unlink(journal)  # what a version that opens /dev/null as a store leaves
    one_line_error(cli(*sweep[:1], "--eps0", "0.1,", *sweep[3:]), "--eps0", "empty")
    one_line_error(cli(*sweep, "--name", "n" * 300, "--db", str(tmp_path / "s.db")),
                   "--name", "200")


class _Html(BaseHTTPRequestHandler):
    def do_POST(self):  # noqa: N802
        body = b"<html><body>" + b"<p>not crackscope</p>" * 500 + b"</body></html>"
        self.send_response(502)
        self.send_header("Content-Type", "text/html")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)

    def log_message(self, *a):
        pass


def test_a_server_that_answers_html_is_one_line(tmp_path):
    httpd = HTTPServer(("127.0.0.1", 0), _Html)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    try:
        r = cli("sweep", "--eps0", "0.4,0.5", "--server",
                f"http://127.0.0.1:{httpd.server_port}", "--out", str(tmp_path / "o"))
    finally:
        httpd.shutdown()
    line = one_line_error(r, "--server", "text/html")
    assert "<html>" not in line and len(line) < 300


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
