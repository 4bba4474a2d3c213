"""Screenshots of the dashboard at 1280×720 in presentation mode (docs/ and README):
``python tools/screenshots.py`` writes docs/present-bearing.png and docs/present-table.png;
``python tools/screenshots.py --rotor`` writes docs/dashboard-rotor.png (the whole rotor, normal
mode, at the gimbal step of its tour).

Headless Debian Chromium (software WebGL). viser's "software WebGL rendering detected"
notice is closed first (it is the browser's state, not the dashboard's).
"""

from __future__ import annotations

import contextlib
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from playwright.sync_api import sync_playwright  # noqa: E402

from app.server import shutdown, start  # noqa: E402

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]


def close_notices(pg) -> None:
    for b in pg.locator(".mantine-Notification-root button").all():
        try:
            b.click(timeout=2000)
        except Exception:  # noqa: BLE001 - already gone
            pass


@contextlib.contextmanager
def dashboard_page(until: str, **start_kwargs):
    """A started dashboard and Chromium at 1280×720 on it, once the page shows ``until``:
    ``(server, dash, page)``; browser and server are closed on the way out."""
    server, dash = start(port=0, **start_kwargs)
    try:
        with sync_playwright() as p:
            b = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
            try:
                pg = b.new_page(viewport={"width": 1280, "height": 720})
                pg.goto(f"http://127.0.0.1:{server.get_port()}/")
                pg.get_by_text(until).first.wait_for(timeout=90000)
                yield server, dash, pg
            finally:
                b.close()
    finally:
        shutdown(server, dash)


def wait_for(cond, seconds: float, what: str) -> None:
    """Poll ``cond`` every 0.1 s; RuntimeError("``what``") after ``seconds``."""
    deadline = time.monotonic() + seconds
    while not cond():
        if time.monotonic() > deadline:
            raise RuntimeError(what)
        time.sleep(0.1)


def main() -> int:
    with dashboard_page("Coil current [A]", present=True) as (server, dash, pg):
        wait_for(lambda: dash.runs["bearing"].sim and dash.runs["bearing"].sim.t_s >= 3.0, 90,
                 "the bearing did not run")
        close_notices(pg)
        time.sleep(2.0)
        pg.screenshot(path=str(ROOT / "docs" / "present-bearing.png"))
        dash.sim.command("system", "table")
        pg.get_by_text("Heave z [µm]").first.wait_for(timeout=90000)
        time.sleep(1.0)
        close_notices(pg)
        t0 = dash.runs["table"].sim.t_s
        dash.sim.trigger("table", "step")
        wait_for(lambda: dash.runs["table"].sim.t_s >= t0 + 0.7, 90, "the table did not run")   # the step inside the 1 s window
        pg.screenshot(path=str(ROOT / "docs" / "present-table.png"))
    print("wrote docs/present-bearing.png, docs/present-table.png")
    return 0


def rotor() -> int:
    """The whole rotor after its tour's gimbal step (normal mode: Campbell panel and orbits in view)."""
    with dashboard_page("Coil currents [A]", preset="xu2017-rotor") as (server, dash, pg):
        view = dash.views["rotor"]
        tour = view.tour
        tour.go(1)
        with server.atomic():
            tour.apply_current()                  # the gimbal step, as its button does
        wait_for(lambda: ("stable at" in view.stability.caption.content and dash.runs["rotor"].sim.t_s >= 2.5
                          and view.scene.tilt.ends_um.get("x", (0, 0))[0] >= 85), 180,
                 "the rotor did not get there")
        pg.get_by_text("Orbit at bearing A", exact=False).first.scroll_into_view_if_needed()
        pg.get_by_text("Software WebGL rendering detected").first.wait_for(timeout=30000)
        close_notices(pg)
        time.sleep(1.0)
        pg.screenshot(path=str(ROOT / "docs" / "dashboard-rotor.png"))
    print("wrote docs/dashboard-rotor.png")
    return 0


if __name__ == "__main__":
    sys.exit(rotor() if "--rotor" in sys.argv[1:] else main())
