"""The addresses other machines can reach this server at: what a shared session's link
should name instead of the loopback address the presenter typed."""

from __future__ import annotations

import ipaddress
import socket

#: an address no packet goes to: connecting a UDP socket only picks the outgoing interface
PROBE = ("10.254.254.254", 1)
WILDCARDS = ("", "0.0.0.0", "::")


def _usable(addr: str) -> bool:
    try:
        ip = ipaddress.ip_address(addr)
    except ValueError:
        return False
    return not (ip.is_loopback or ip.is_link_local or ip.is_unspecified or ip.is_multicast)


def interface_addresses() -> list[str]:
    """This machine's non-loopback IPv4 addresses (the outgoing one first)."""
    found: list[str] = []
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.connect(PROBE)
            found.append(s.getsockname()[0])
    except OSError:  # no route at all: no network
        pass
    try:
        infos = socket.getaddrinfo(socket.gethostname(), None, socket.AF_INET)
    except OSError:
        infos = []
    found += [info[4][0] for info in infos]
    return [a for i, a in enumerate(found) if _usable(a) and a not in found[:i]]


def reachable_addresses(host: str) -> list[str]:
    """Where a server listening on ``host`` can be reached from the LAN: every interface
    for a wildcard host, the host itself when it is not loopback, none for loopback."""
    if host in WILDCARDS:
        return interface_addresses()
    return [host] if _usable(host) else []
