"""The Host a browser may name when it connects to a server bound to loopback (DNS rebinding).

A server on 127.0.0.1 can only be reached from this machine, but a web page from anywhere can
reach it through the browser: its site's name is made to resolve to 127.0.0.1 (DNS rebinding),
and the page's requests then go to this server with that name as their ``Host`` and their
``Origin``.  An origin check that compares the two passes.  So on loopback the ``Host`` must
be an address or ``localhost``, names that no other site can take.  A server bound to another
address is meant to be reached by other machines, under whatever name the LAN gives this one:
no ``Host`` is refused there (the token and the origin check still apply), as in Jupyter.
"""

from __future__ import annotations

import ipaddress
import socket
import urllib.parse

__all__ = ["binds_loopback", "host_refusal"]


def binds_loopback(host: str) -> bool:
    """Whether ``host`` (a bind address or name) is this machine's loopback only."""
    name = host.strip("[]")
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        pass
    try:
        infos = socket.getaddrinfo(name, None, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError):
        return False
    return bool(infos) and all(ipaddress.ip_address(info[4][0]).is_loopback for info in infos)


def host_refusal(host_header: str | None, bound_host: str) -> str | None:
    """Why a request naming ``host_header`` is refused by a server bound to ``bound_host``
    (module docstring), or None."""
    if not binds_loopback(bound_host):
        return None
    if host_header is None:
        return "request without a Host header"
    try:
        name = urllib.parse.urlsplit(f"//{host_header}").hostname
    except ValueError:
        name = None
    if name is not None:
        if name == "localhost" or name.endswith(".localhost"):  # loopback (RFC 6761)
            return None
        try:
            ipaddress.ip_address(name)
            return None
        except ValueError:
            pass
    return (
        f"request for the host {host_header[:80]!r}: this server is on loopback and answers "
        "only to an address or localhost (another name is a web page reaching it through "
        "DNS rebinding)"
    )
