"""Browser tests: Debian's Chromium (no download) driven by Playwright against a live server.

Importing this module skips the importing test module when Playwright or ``/usr/bin/chromium``
is missing. The fixtures ``browser`` and ``live`` (one Chromium and one started dashboard per
test module) are in ``tests/conftest.py``; :func:`open_page` opens the dashboard in a tab.
"""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import numpy as np
import polling
import pytest

sync_api = pytest.importorskip("playwright.sync_api")
CHROMIUM = Path("/usr/bin/chromium")
if not CHROMIUM.exists():  # pragma: no cover
    pytest.skip("needs /usr/bin/chromium", allow_module_level=True)

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
#: ceiling of every wait, in seconds (the one of tests/polling.py): CI shares its cores with other
#: work, so a condition is polled until it holds, and only a run that never gets there fails (a
#: page load under software WebGL on a machine with both cores busy takes tens of seconds)
CEILING_S = polling.CEILING_S
CEILING_MS = int(CEILING_S * 1000)
#: a projector's page size (issue 22's walk): the 3D view between the panels is then 488 px wide
VIEW_720 = {"width": 1280, "height": 720}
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


def canvas_png(pg) -> np.ndarray:
    """A screenshot of the 3D view (the page's largest canvas; uPlot draws on canvases too), RGB."""
    from PIL import Image

    boxes = [b for b in (c.bounding_box() for c in pg.locator("canvas").all()) if b]
    box = max(boxes, key=lambda b: b["width"] * b["height"])
    shot = pg.screenshot(clip=box)
    return np.asarray(Image.open(io.BytesIO(shot)).convert("RGB")).astype(int)


def red_px(pg, below: float = 0.4) -> int:
    """Strongly red pixels of the 3D view below ``below`` of its height: where the rotor, its coils
    and backup rings are drawn (above them the orbit inset's always red clearance circle)."""
    a = canvas_png(pg)
    a = a[int(a.shape[0] * below):]
    return int(((a[..., 0] - a[..., 1] > 80) & (a[..., 0] - a[..., 2] > 80)).sum())


def changed_px(a: np.ndarray, b: np.ndarray) -> int:
    """Pixels that differ visibly between two shots of the same size (summed RGB change > 60)."""
    return int((np.abs(a - b).sum(axis=2) > 60).sum())


def settled_canvas(pg, differs_from: np.ndarray | None = None, dt: float = 0.3) -> np.ndarray:
    """The 3D view once two screenshots in a row agree (software WebGL draws a few frames after a
    change) and, given ``differs_from``, differ from it: two equal shots of the picture from
    before the change (it has not reached the page yet) are not taken for the new one. Polled up
    to the ceiling; a view that never gets there fails."""
    shots: list[np.ndarray] = []

    def settled() -> bool:
        shots.append(canvas_png(pg))
        del shots[:-2]
        return (len(shots) == 2 and shots[0].shape == shots[1].shape and changed_px(shots[0], shots[1]) == 0
                and (differs_from is None or shots[1].shape != differs_from.shape
                     or changed_px(shots[1], differs_from) > 0))

    assert wait_until(settled, CEILING_S, dt), "the 3D view never settled" + (
        "" if differs_from is None else " on a picture other than the one before the change")
    return shots[-1]
