"""Origin and Host checks on every HTTP request and websocket handshake of the dashboard.

Without them any web page the user visits could open ``ws://127.0.0.1:<port>``, receive the
whole state and drive the simulation (a browser sends the page's ``Origin`` but does not stop
the connection), and a DNS-rebinding page could even load the dashboard under its own name
(``Host: evil.example``). Accepted are only the names the server itself serves:

* ``Host``: the address the connection arrived on, ``localhost``, ``127.0.0.1``, ``[::1]``
  (each with the bound port), and the host:port of any ``--allow-origin``;
* ``Origin`` (when the client sends one; a browser always does): ``http://`` + one of those
  hosts, or exactly an ``--allow-origin`` value. Requests without ``Origin`` come from
  programs on this machine or the page's own navigation, not from another site's script.

Anything else gets ``403 Forbidden`` before the handshake completes, so no state is sent.
The same hook bounds the size of one client message (:attr:`OriginPolicy.max_message_bytes`).

How it hooks into viser (it has no option for this): :func:`app.viser_private.serving` wraps
the one ``websockets.asyncio.server.serve`` call viser makes, and for a server constructed
inside :func:`guarded` chains :meth:`OriginPolicy.check` before viser's own
``process_request``, which websockets calls for the page, its assets and the websocket
upgrade alike. Other servers are left exactly as viser makes them.
"""

from __future__ import annotations

import http
import ipaddress
from dataclasses import dataclass, field
from typing import Any, Callable
from urllib.parse import urlsplit

import websockets.asyncio.server
from websockets.datastructures import Headers
from websockets.frames import CloseCode
from websockets.http11 import Response

from . import viser_private

LOOPBACK_NAMES = ("localhost", "127.0.0.1", "[::1]")


def _host_port(netloc: str, default_port: int | None) -> tuple[str, int | None] | None:
    """``'Example:80'`` -> ``('example', 80)``; IPv6 stays bracketed; None when malformed."""
    netloc = netloc.strip().lower()
    if not netloc or any(c in netloc for c in "/@?# \t"):
        return None
    if netloc.startswith("["):
        end = netloc.find("]")
        if end < 0:
            return None
        host, rest = netloc[:end + 1], netloc[end + 1:]
        if rest and not rest.startswith(":"):
            return None
        port_text = rest[1:] if rest else ""
    else:
        host, _, port_text = netloc.partition(":")
    if port_text:
        if not (port_text.isascii() and port_text.isdigit()) or len(port_text) > 5:
            return None
        return host, int(port_text)
    return host, default_port


def _bracket(ip: str) -> str:
    try:
        return f"[{ip}]" if isinstance(ipaddress.ip_address(ip), ipaddress.IPv6Address) else ip
    except ValueError:
        return ip.lower()


def normalise_origin(text: str) -> str:
    """An ``--allow-origin`` value as a browser sends it: ``scheme://host[:port]``, lower case."""
    parts = urlsplit(text.strip())
    if parts.scheme not in ("http", "https") or not parts.netloc or parts.path not in ("", "/") \
            or parts.query or parts.fragment or parts.username is not None:
        raise ValueError(f"--allow-origin must look like http://host:port, got {text!r}")
    hp = _host_port(parts.netloc, None)
    if hp is None:
        raise ValueError(f"--allow-origin must look like http://host:port, got {text!r}")
    host, port = hp
    return f"{parts.scheme}://{host}" + (f":{port}" if port is not None else "")


@dataclass
class OriginPolicy:
    """Which ``Host`` and ``Origin`` values the server accepts (see the module docstring)."""

    bind_host: str = "127.0.0.1"
    allow_origins: tuple[str, ...] = ()
    refused: list[tuple[str, str]] = field(default_factory=list)   # (why, value), newest last
    #: largest message a client may send (viser allows 50 MB; this page's clients send a few
    #: hundred bytes per GUI change). A larger one ends that connection as soon as its frame
    #: header arrives, before its payload is buffered (see :class:`SizeRefusingConnection`).
    max_message_bytes: int = 1 << 20
    #: the hooks :func:`guarded` gave viser's websocket server (None: not serving)
    hooks: Any = field(default=None, repr=False)

    def __post_init__(self) -> None:
        self.allow_origins = tuple(normalise_origin(o) for o in self.allow_origins)

    def _own_hosts(self, local_ip: str) -> set[str]:
        hosts = set(LOOPBACK_NAMES) | {_bracket(local_ip)}
        if self.bind_host not in ("", "0.0.0.0", "::"):
            hosts.add(_bracket(self.bind_host))
        return hosts

    def _extra(self) -> set[tuple[str, int | None]]:
        out = set()
        for o in self.allow_origins:
            scheme, _, netloc = o.partition("://")
            hp = _host_port(netloc, 443 if scheme == "https" else 80)
            if hp is not None:
                out.add(hp)
        return out

    def refusal(self, headers: Any, local_address: tuple) -> str | None:
        """Why a request with these headers, arriving on ``local_address``, is refused (None: accepted)."""
        local_ip, local_port = str(local_address[0]), int(local_address[1])
        own = self._own_hosts(local_ip)
        extra = self._extra()
        host_values = headers.get_all("Host") if hasattr(headers, "get_all") else [headers.get("Host")]
        if len(host_values) != 1 or not host_values[0]:
            return "missing or repeated Host header"
        hp = _host_port(host_values[0], 80)
        if hp is None or not ((hp[0] in own and hp[1] == local_port) or hp in extra):
            return f"Host {host_values[0]!r} is not a name of this server"
        origins = headers.get_all("Origin") if hasattr(headers, "get_all") else [headers.get("Origin")]
        origins = [o for o in origins if o is not None]
        if not origins:
            return None
        if len(origins) > 1:
            return "repeated Origin header"
        origin = origins[0].strip().lower()
        if origin in self.allow_origins:
            return None
        scheme, sep, netloc = origin.partition("://")
        hp = _host_port(netloc, 80) if sep and scheme == "http" else None
        if hp is None or hp[0] not in own or hp[1] != local_port:
            return f"Origin {origins[0]!r} is not this server (use --allow-origin to add it)"
        return None

    def check(self, connection: Any, request: Any) -> Response | None:
        """``process_request`` hook: a 403 response for a foreign Host or Origin, else None."""
        why = self.refusal(request.headers, connection.local_address)
        if why is None:
            return None
        self.refused.append((why, request.path))
        del self.refused[:-100]
        body = f"403 Forbidden: {why}\n".encode()
        return Response(http.HTTPStatus.FORBIDDEN, "Forbidden",
                        Headers([("Content-Type", "text/plain; charset=utf-8"),
                                 ("Content-Length", str(len(body))), ("Connection", "close")]), body)


#: what the tab whose message was too big shows (a close reason: at most 123 bytes)
TOO_BIG_REASON = "Not applied: a value over 1 MiB was refused; the page reconnected and the values in use are kept"


class SizeRefusingConnection(websockets.asyncio.server.ServerConnection):
    """A connection whose too-big message is refused *with a message in that tab*.

    websockets ends such a connection with close code 1009 and its own reason, which viser's
    client shows nowhere (it reconnects silently). viser's client shows a close reason as a red
    "Connection rejected" notification only for close code 1002 (protocol error), so that is
    the code used here, with :data:`TOO_BIG_REASON`: the notification appears in exactly the
    tab that sent the message, which then reconnects as usual. Nothing of the payload is read."""

    def __init__(self, protocol: Any, *args: Any, **kwargs: Any):
        fail = protocol.fail

        def fail_with_message(code: int, reason: str = "") -> None:
            if code == CloseCode.MESSAGE_TOO_BIG:
                code, reason = CloseCode.PROTOCOL_ERROR, TOO_BIG_REASON
            fail(code, reason)

        protocol.fail = fail_with_message
        super().__init__(protocol, *args, **kwargs)


def guarded(policy: OriginPolicy, host: str, port: int, first: Callable | None = None,
            process_response: Callable | None = None):
    """Construct the ``ViserServer(host=host, port=port)`` inside this block to put ``policy``
    in front of it (:func:`app.viser_private.serving` adds the hooks to the websocket server
    viser starts before its constructor returns). ``first(connection, request)``, if given,
    answers an accepted request before viser's file server does (a Response) or passes it on
    (None); ``process_response(connection, request, response)`` sees every response."""
    def process_request(connection: Any, request: Any):
        refused = policy.check(connection, request)
        if refused is not None:
            return refused
        return first(connection, request) if first is not None else None

    policy.hooks = viser_private.ServeHooks(process_request=process_request, process_response=process_response,
                                            max_size=policy.max_message_bytes,
                                            create_connection=SizeRefusingConnection)
    return viser_private.serving(policy.hooks, host, port)


def forget(policy: OriginPolicy) -> None:
    """Drop a stopped server's entry."""
    if policy.hooks is not None:
        viser_private.forget(policy.hooks)
