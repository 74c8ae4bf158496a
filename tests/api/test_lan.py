"""The addresses a shared session's link names: none for a loopback server, the host
itself for one bound to an address, and for a server on every interface addresses at
which it really answers (a real uvicorn server bound to 0.0.0.0)."""

from __future__ import annotations

import ipaddress
import threading
import time

import httpx
import pytest
import uvicorn

from crackscope.api.app import create_app
from crackscope.api.lan import interface_addresses, reachable_addresses
from crackscope.api.settings import Settings
from crackscope.api.testing import free_port

pytestmark = pytest.mark.timeout(60)


def test_loopback_servers_have_no_lan_address_and_bound_ones_their_own():
    assert reachable_addresses("127.0.0.1") == [] and reachable_addresses("::1") == []
    assert reachable_addresses("192.168.1.4") == ["192.168.1.4"]
    for addr in reachable_addresses("0.0.0.0"):
        assert not ipaddress.ip_address(addr).is_loopback


def test_a_server_on_every_interface_answers_at_the_addresses_it_reports(tmp_path):
    if not interface_addresses():
        pytest.skip("this machine has no network interface besides loopback")
    port = free_port()
    settings = Settings(host="0.0.0.0", port=port, warmup=False, db_path=tmp_path / "j.db")
    server = uvicorn.Server(uvicorn.Config(create_app(settings), host="0.0.0.0", port=port,
                                           log_level="warning"))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    try:
        while not server.started:
            assert thread.is_alive()
            time.sleep(0.05)
        for addr in reachable_addresses(settings.host):
            assert httpx.get(f"http://{addr}:{port}/api/health", timeout=10).status_code == 200
    finally:
        server.should_exit = True
        thread.join(10)
