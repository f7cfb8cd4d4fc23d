"""Starting and stopping viser the way a command-line tool should, on the host and port asked.

viser 1.1.1 listens on 0.0.0.0 by default, silently moves to port+1, +2, ... when the port is
taken, and prints a banner (and "Server stopped") on stdout even with verbose=False. Here: the
host is always given (127.0.0.1 unless the user asks), a busy port is a usage error (checked by
binding it first, and by the port viser reports), port 0 means any free port, and viser's
stdout is swallowed while it starts and stops. This is the one module that imports viser.
"""

from __future__ import annotations

import contextlib
import errno
import io
import ipaddress
import secrets
import socket
from typing import Any

from rigc.diagnostics import UsageError

EXTRA_HINT = "rigc view needs viser, in rigc's 'view' extra: pip install 'rigc[view]'"


def require_viser() -> Any:
    """The viser module, or a one-line UsageError (exit 2) naming the extra to install."""
    try:
        import viser
    except ImportError:
        raise UsageError(EXTRA_HINT) from None
    return viser


def check_port_free(host: str, port: int) -> None:
    """A UsageError unless (host, port) can be listened on now (port 0: any free port)."""
    if not 0 <= port <= 65535:
        raise UsageError(f"rigc view: --port must be between 0 and 65535, got {port}")
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise UsageError(f"rigc view: --host '{host}' does not resolve: {exc.strerror}") from None
    family, _, _, _, address = infos[0]
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as asyncio's server does
        try:
            probe.bind(address)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise UsageError(
                    f"rigc view: port {port} on {host} is in use; pass another --port, or --port 0 for any free port"
                ) from None
            raise UsageError(f"rigc view: cannot listen on {host}:{port}: {exc.strerror}") from None


def start_server(host: str, port: int) -> Any:
    """A running viser server bound exactly to (host, port), its banner not printed."""
    viser = require_viser()
    check_port_free(host, port)
    with contextlib.redirect_stdout(io.StringIO()):
        server = viser.ViserServer(host=host, port=port, verbose=False)
    if port and server.get_port() != port:  # taken between the check and viser's bind
        stop_server(server)
        raise UsageError(f"rigc view: port {port} on {host} is in use; pass another --port")
    return server


def stop_server(server: Any) -> None:
    with contextlib.redirect_stdout(io.StringIO()):
        server.stop()


def page_url(host: str, port: int, token: str | None = None) -> str:
    """The page's URL; with a token, viser's `?websocket=` parameter points the page's websocket
    at the path /TOKEN, which the server sees for every client (`client_path`)."""
    if host in ("0.0.0.0", "::"):
        host = socket.gethostname()  # a wildcard is not an address a browser can open
    shown = f"[{host}]" if ":" in host else host
    if token is None:
        return f"http://{shown}:{port}/"
    return f"http://{shown}:{port}/?websocket=ws://{shown}:{port}/{token}"


def is_loopback(host: str) -> bool:
    """Whether --host serves this machine only (editing is on there by default)."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def edit_token() -> str:
    return secrets.token_urlsafe(16)


def client_path(server: Any, client_id: int) -> str | None:
    """The path of a client's websocket request (viser 1.1.1 keeps the connection in its
    websocket server; the page's `?websocket=` URL sets the path)."""
    connection = server._websock_server._live_connections.get(client_id)
    request = getattr(connection, "request", None)
    return None if request is None else request.path
