"""Servers in tests: a free loopback port, and a dashboard that is built but not started
(the tests drive its simulator themselves)."""

from __future__ import annotations

import contextlib
import socket


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def unstarted_dashboard(preset: str = "xu2017"):
    import viser

    from app.dashboard import Dashboard

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    d = Dashboard(server, preset=preset, start=False)
    try:
        yield d
    finally:
        d.stop()
        server.stop()


def tick_until(d, cond, timeout: float | None = None) -> bool:
    """Tick an unstarted dashboard's sim thread by hand until ``cond()`` holds
    (``tests/polling.py``'s ceiling)."""
    from polling import CEILING_S, wait_until

    def ticked() -> bool:
        d.sim.tick(0.02)
        return cond()

    return wait_until(ticked, CEILING_S if timeout is None else timeout, 0.01)
