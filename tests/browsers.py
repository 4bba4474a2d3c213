"""Browser tests: Debian's Chromium (no download) driven by Playwright against a live server.

Importing this module skips the importing test module when Playwright or ``/usr/bin/chromium``
is missing. The fixtures ``browser`` and ``live`` (one Chromium and one started dashboard per
test module) are in ``tests/conftest.py``; :func:`open_page` opens the dashboard in a tab.
"""

from __future__ import annotations

import contextlib
import re
from pathlib import Path

import polling
import pytest

sync_api = pytest.importorskip("playwright.sync_api")
CHROMIUM = Path("/usr/bin/chromium")
if not CHROMIUM.exists():  # pragma: no cover
    pytest.skip("needs /usr/bin/chromium", allow_module_level=True)

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
#: ceiling of every wait, in seconds: CI shares its cores with other work, so a condition is
#: polled until it holds, and only a run that never gets there fails (a page load under software
#: WebGL on a machine with both cores busy takes tens of seconds)
CEILING_S = 90.0
CEILING_MS = int(CEILING_S * 1000)
#: the status line once the simulator runs
RUNNING = re.compile(r"· running ·")


@contextlib.contextmanager
def chromium():
    """A headless Chromium, closed on the way out."""
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
        try:
            yield b
        finally:
            b.close()


@contextlib.contextmanager
def live_server(**kwargs):
    """A started dashboard (``app.server.start``) on a free loopback port: ``(server, dash)``."""
    from servers import free_port

    from app.server import shutdown, start

    server, dash = start(port=free_port(), **kwargs)
    try:
        yield server, dash
    finally:
        shutdown(server, dash)


def open_page(browser, server, viewport: dict | None = None, until=RUNNING, **kwargs):
    """A new tab on ``server``'s dashboard, once it shows ``until`` (text or pattern)."""
    pg = browser.new_page(viewport=viewport or {"width": 1400, "height": 1000}, **kwargs)
    pg.set_default_timeout(CEILING_MS)
    pg.goto(f"http://127.0.0.1:{server.get_port()}/")
    pg.get_by_text(until).first.wait_for(timeout=CEILING_MS)
    return pg


def wait_until(cond, timeout: float = CEILING_S, dt: float = 0.05) -> bool:
    return polling.wait_until(cond, timeout, dt)
