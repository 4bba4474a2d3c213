"""Check the address the dashboard is to serve on before viser binds it.

viser, asked for a busy port, silently serves on the next free one (and at 65535 fails with
an ``OverflowError`` on its thread and hangs the caller); an address that is not on this
machine makes it retry for a minute. So the address is resolved and bound here first, with
a bounded wait, and every failure is one line (:class:`BindError`). A busy port is an error
unless the user asked for ``--port 0`` (any free port) or ``--next-free-port``.
"""

from __future__ import annotations

import errno
import socket
import threading

RESOLVE_TIMEOUT_S = 1.5


class BindError(ValueError):
    """The dashboard cannot serve on the address asked for (one line, for users)."""


def _resolve(host: str, port: int) -> list[tuple]:
    try:   # a literal address needs no lookup
        return socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE | socket.AI_NUMERICHOST)
    except socket.gaierror:
        pass
    out: list = []
    err: list = []

    def lookup() -> None:
        try:
            out.extend(socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE))
        except (OSError, UnicodeError) as exc:
            err.append(exc)

    t = threading.Thread(target=lookup, daemon=True, name="maglev-resolve")
    t.start()
    t.join(RESOLVE_TIMEOUT_S)
    if t.is_alive():
        raise BindError(f"cannot serve on {host}: the name did not resolve within {RESOLVE_TIMEOUT_S:g} s")
    if err or not out:
        raise BindError(f"cannot serve on {host}: unknown host name")
    return out


def _try_bind(infos: list[tuple], port: int) -> OSError | None:
    for family, kind, proto, _, addr in infos:
        s = socket.socket(family, kind, proto)
        try:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)   # as asyncio's create_server
            if family == socket.AF_INET6:
                s.setsockopt(socket.IPPROTO_IPV6, socket.IPV6_V6ONLY, 1)
            s.bind((addr[0], port, *addr[2:]))
        except OSError as exc:
            return exc
        finally:
            s.close()
    return None


def _describe(host: str, port: int, exc: OSError) -> str:
    if exc.errno == errno.EADDRINUSE:
        return (f"port {port} on {host} is busy (another server?); choose another --port, "
                "--port 0 for any free port, or --next-free-port")
    if exc.errno == errno.EADDRNOTAVAIL:
        return f"cannot serve on {host}: that address is not on this machine"
    if exc.errno == errno.EACCES:
        return f"cannot serve on {host}:{port}: permission denied (ports below 1024 need privileges)"
    return f"cannot serve on {host}:{port}: {exc.strerror or exc}"


def choose_port(host: str, port: int, next_free: bool = False) -> int:
    """The port to hand to viser: ``port`` itself if it can be bound; with ``next_free`` the
    first bindable one above it; ``0`` stays 0 (the OS picks). Raises :class:`BindError`."""
    if not 0 <= port <= 65535:
        raise BindError(f"--port must be 0 … 65535, got {port}")
    infos = _resolve(host, port)
    candidates = range(port, 65536) if next_free and port != 0 else (port,)
    first_exc: OSError | None = None
    for p in candidates:
        exc = _try_bind(infos, p)
        if exc is None:
            return p
        first_exc = first_exc or exc
        if exc.errno != errno.EADDRINUSE:
            break
    assert first_exc is not None
    if next_free and first_exc.errno == errno.EADDRINUSE:
        raise BindError(f"no free port on {host} from {port} to 65535")
    raise BindError(_describe(host, port, first_exc))
