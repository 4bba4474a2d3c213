"""Start the dashboard: a viser server on 127.0.0.1, the page, the sim thread.

``main()`` blocks until Ctrl-C (or SIGTERM), then stops the sim thread and the server.
No share link and nothing fetched from the network: the page is served from viser's
bundled client.
"""

from __future__ import annotations

import gc
import os
import signal
import sys
import threading
import time
from typing import TYPE_CHECKING, Callable

import viser

from . import message_gate, origin_guard, scene_render, slow_clients, viser_private
from .binding import BindError, choose_port
from .startup import LOADING, Splash, page_head, security_headers

if TYPE_CHECKING:
    from .dashboard import Dashboard


def open_server(host: str = "127.0.0.1", port: int = 8080, allow_origins: tuple[str, ...] = (),
                next_free_port: bool = False, splash: Splash | None = None) -> viser.ViserServer:
    """A viser server on exactly ``host:port`` (see :mod:`app.binding`), behind the Origin and
    Host checks of :mod:`app.origin_guard`, every response with the page's security headers
    (:func:`app.startup.security_headers`), every client message through the allow-list of
    :mod:`app.message_gate`; with ``splash``, its page is the one that already shows the title
    and the start-up state (:mod:`app.startup`). Raises :class:`BindError` or
    :class:`~app.viser_private.UnsupportedViser` (one line each)."""
    viser_private.check_library()
    policy = origin_guard.OriginPolicy(bind_host=host, allow_origins=tuple(allow_origins))
    chosen = choose_port(host, port, next_free_port)
    with origin_guard.guarded(policy, host, chosen, first=splash.respond if splash is not None else None,
                              process_response=security_headers):
        server = viser.ViserServer(host=host, port=chosen, label="Maglev Lab", verbose=False)
    try:
        viser_private.check_server(server)
    except viser_private.UnsupportedViser:
        server.stop()
        raise
    message_gate.install(server)
    server.slow_clients = slow_clients.SlowClientGuard(server)   # type: ignore[attr-defined]
    server.origin_policy = policy   # type: ignore[attr-defined] - tests read what was refused
    server.splash = splash          # type: ignore[attr-defined]
    if chosen != 0 and server.get_port() != chosen:   # taken between the check and viser's bind
        got = server.get_port()
        server.stop()
        raise BindError(f"port {chosen} on {host} became busy while starting (viser moved to {got})")
    return server


#: GIL switch interval while the page is being built: the thread that serves the page waits at
#: most this long for the GIL each time it wakes (Python's default is 5 ms), so the title goes
#: out while the main thread builds the scene and the controls
STARTUP_SWITCH_INTERVAL_S = 0.0005


#: seconds after the bearing is first shown that the parameter map's two worker processes start
#: (``maglev dashboard``): the page's own start needs both cores first (viser's client 1.5–3 s of a
#: core, the server ~2 s), and a first map then waits for no process start
MAP_PRESTART_S = 5.0


def start(host: str = "127.0.0.1", port: int = 8080, preset: str | None = None, present: bool = False,
          on_listening: Callable[[viser.ViserServer], None] | None = None,
          allow_origins: tuple[str, ...] = (), next_free_port: bool = False,
          map_prestart_s: float | None = None,
          ) -> tuple[viser.ViserServer, Dashboard]:
    """Start server and dashboard without blocking (tests and the benchmark use this).

    ``on_listening`` is called as soon as the page shows the title and "starting the
    simulator…" (``main`` prints the address then); ``present`` starts in presentation mode.
    A busy port or an address not on this machine raises :class:`BindError` (one line)."""
    # The server listens first, its page already showing the title and "starting the
    # simulator…" (app/startup.py: Splash): a browser loads it and viser's script while the
    # models, scipy and the kernels' modules are imported; the scene and the controls reach it
    # as they are built.
    splash = Splash(dark=present)
    server = open_server(host, port, allow_origins, next_free_port, splash=splash)
    switch = sys.getswitchinterval()
    try:
        head = page_head(server, dark=present)   # theme, title, "starting the simulator…" first
        sys.setswitchinterval(STARTUP_SWITCH_INTERVAL_S)
        if on_listening is not None:
            on_listening(server)
        scene_render.configure(server)     # cheap lighting: no environment map, no shadows
        from .dashboard import Dashboard  # noqa: PLC0415 - see above

        dash = Dashboard(server, preset=preset, head=head, present=present, map_prestart_s=map_prestart_s)
        splash.show(LOADING)               # a page loaded from now on: the simulator runs
    except BaseException:
        server.stop()
        raise
    finally:
        sys.setswitchinterval(switch)
    return server, dash


def shutdown(server: viser.ViserServer, dash: Dashboard) -> None:
    dash.stop()
    guard = getattr(server, "slow_clients", None)
    if guard is not None:
        guard.stop()
    server.stop()
    policy = getattr(server, "origin_policy", None)
    if policy is not None:
        origin_guard.forget(policy)


def main(host: str = "127.0.0.1", port: int = 8080, preset: str | None = None, hard_exit: bool = True,
         present: bool = False, allow_origins: tuple[str, ...] = (), next_free_port: bool = False) -> int:
    """Serve until Ctrl-C. With ``hard_exit`` the process ends right after the clean shutdown
    (sim thread joined, server stopped): the interpreter's own teardown of viser's worker
    pool otherwise adds seconds."""
    t0 = time.perf_counter()

    def listening(server: viser.ViserServer) -> None:
        # the address as soon as the page shows the title and the starting state
        url = address(host, server.get_port())
        print(f"Maglev Lab dashboard: {url}   (Ctrl-C to stop)", flush=True)

    # Python's cyclic garbage collector is paused while the page is built: the imports and the
    # page are ~160k objects that all stay alive, and its two or three full collections over
    # them cost 0.06-0.13 s of the start-up's CPU. Then they are frozen (they live as long as
    # this process), so the full collections that come later, on whichever thread allocates
    # (the sim thread), do not traverse them either.
    gc.disable()
    try:
        server, dash = start(host, port, preset, present=present, on_listening=listening,
                             allow_origins=allow_origins, next_free_port=next_free_port,
                             map_prestart_s=MAP_PRESTART_S)
    finally:
        gc.freeze()
        gc.enable()
    print(f"simulator ready in {time.perf_counter() - t0:.1f} s", flush=True)
    done = threading.Event()
    previous = signal.signal(signal.SIGTERM, lambda *_: done.set()) if threading.current_thread() is threading.main_thread() else None
    try:
        while not done.wait(0.2):
            pass
    except KeyboardInterrupt:
        pass
    finally:
        t1 = time.perf_counter()
        shutdown(server, dash)
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        print(f"stopped in {time.perf_counter() - t1:.2f} s", file=sys.stderr, flush=True)
    if hard_exit:
        sys.stdout.flush()
        os._exit(0)
    return 0


def address(host: str, port: int) -> str:
    """The page's address for a bound host: ``http://[::1]:8792`` (an IPv6 literal bracketed),
    ``http://127.0.0.1:8792`` for the any-address."""
    shown = {"0.0.0.0": "127.0.0.1", "": "127.0.0.1", "::": "[::1]"}.get(host)
    if shown is None:
        shown = f"[{host.strip('[]')}]" if ":" in host else host
    return f"http://{shown}:{port}"


def serve_cli(args, usage_error: type[Exception]) -> int:
    """``maglev dashboard``: flags checked, every start-up failure one line (``usage_error``)."""
    try:
        allow = tuple(origin_guard.normalise_origin(o) for o in args.allow_origin)
    except ValueError as exc:
        raise usage_error(str(exc)) from None
    try:
        return main(host=args.host, port=args.port, preset=args.preset, present=args.present, allow_origins=allow,
                    next_free_port=args.next_free_port)
    except (BindError, viser_private.UnsupportedViser) as exc:
        raise usage_error(str(exc)) from None
