"""Screenshots of the dashboard at 1280×720 in presentation mode (docs/ and README):
``python tools/screenshots.py`` writes docs/present-bearing.png (PID only held as the reference,
then C_g + RC on) and docs/present-table.png (just after a push at a corner: the table tilts);
``python tools/screenshots.py --rotor`` writes docs/dashboard-rotor.png (the whole rotor, normal
mode, at the gimbal step of its tour); ``python tools/screenshots.py --dashboard`` writes
docs/dashboard.png (the README's: the bearing at 1280×720, normal mode, its PID sliders with the
stable ranges marked); ``--looks`` docs/look-{normal,present}-{light,dark}.png (the bearing in
normal and presentation mode, light and dark) and docs/look-present-dark-controls.png (presentation
mode with the controls opened from their rail).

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


def tour_step(server, view, index: int) -> None:
    """Apply tour step ``index`` of ``view``, as its *apply* button does."""
    view.tour.go(index - view.tour.index)
    with server.atomic():
        view.tour.apply_current()


def charts_in_view(pg) -> int:
    """Charts fully on the 1280×720 page, each as wide as the plots panel (a held reference once
    redrew them at their legend's width: see /work/notes/audit-checklist.md)."""
    return pg.evaluate("""() => [...document.querySelectorAll('.uplot')].filter(c => {
        const r = c.getBoundingClientRect();
        return r.top >= 0 && r.bottom <= innerHeight && r.width > 600; }).length""")


def main() -> int:
    """The bearing with PID only held as the reference (dashed) and C_g + RC on: the coil
    current's ripple and DC, the spectrum's lines, the figures before / after. The table just
    at the end of a 20 ms push at a corner (0.05 s plot window): roll and pitch of ≈ 4 mrad, drawn
    tilted in 3D."""
    with dashboard_page("Coil current [A]", present=True) as (server, dash, pg):
        view, run = dash.views["bearing"], dash.runs["bearing"]
        wait_for(lambda: run.sim and run.sim.t_s >= 1.0, 90, "the bearing did not run")
        tour_step(server, view, 0)                              # PID only
        t0 = run.sim.t_s
        wait_for(lambda: run.sim.t_s >= t0 + 2.0, 90, "PID only did not run")
        dash.sim.command("hold")
        pg.get_by_text("Reference", exact=False).first.wait_for(state="attached", timeout=90000)
        tour_step(server, view, 1)                              # C_g on
        tour_step(server, view, 2)                              # RC on
        t0 = run.sim.t_s
        wait_for(lambda: run.sim.t_s >= t0 + 3.0, 120, "C_g + RC did not run")
        close_notices(pg)
        wait_for(lambda: charts_in_view(pg) >= 2, 60, "two charts are not in view")
        time.sleep(1.0)
        pg.screenshot(path=str(ROOT / "docs" / "present-bearing.png"))
        dash.sim.command("clear_reference")
        dash.sim.command("system", "table")
        pg.get_by_text("Heave z [µm]").first.wait_for(timeout=90000)
        table, trun = dash.views["table"], dash.runs["table"]
        wait_for(lambda: trun.sim is not None and trun.sim.t_s >= 0.5, 90, "the table did not run")
        dash.sim.trigger("table", "step")                       # lift-off from the stops
        t0 = trun.sim.t_s
        wait_for(lambda: trun.sim.t_s >= t0 + 1.5, 90, "the table did not lift off")
        close_notices(pg)
        dash.sim.command("speed", 0.01)                         # slow motion: pause near the largest tilt
        dash.sim.command("window", 0.05)                        # the 20 ms push over 40 % of each chart
        tour_step(server, table, 2)                             # push at a corner (x 40, y 30 mm)
        t0 = trun.sim.t_s
        wait_for(lambda: trun.sim.t_s >= t0 + 0.018, 120, "the push did not run")
        dash.sim.command("pause")                               # the tilt in 3D too
        time.sleep(2.0)
        wait_for(lambda: charts_in_view(pg) >= 2, 60, "two charts are not in view")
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
        close_notices(pg)                         # (app/software_gl.py closes viser's own at once)
        time.sleep(1.0)
        pg.screenshot(path=str(ROOT / "docs" / "dashboard-rotor.png"))
    print("wrote docs/dashboard-rotor.png")
    return 0


def dashboard() -> int:
    """The bearing at the paper's values, normal mode: the controls at the PID folder, each gain's
    slider under its box with the stable range marked (once the analysis has them all)."""
    with dashboard_page("Coil current [A]") as (server, dash, pg):
        view, run = dash.views["bearing"], dash.runs["bearing"]
        wait_for(lambda: run.sim and run.sim.t_s >= 1.0, 90, "the bearing did not run")
        bands = view.track_bands

        def all_marked() -> bool:
            results, _ = dash.analysis.snapshot("bearing")
            return all(bands.bands(results, name, run.values)[1] for name in bands.items)

        wait_for(all_marked, 300, "the stable ranges were not found")
        pg.get_by_role("tab", name="controls").click()
        pg.get_by_text("rotor & bearing", exact=True).first.evaluate("e => e.scrollIntoView({block: 'start'})")
        close_notices(pg)
        time.sleep(1.5)
        pg.screenshot(path=str(ROOT / "docs" / "dashboard.png"))
    print("wrote docs/dashboard.png")
    return 0


def looks() -> int:
    """The bearing at its paper values in the four looks (issue 22's walk): normal and
    presentation mode, light and dark, docs/look-{normal,present}-{light,dark}.png."""
    with dashboard_page("Coil current [A]") as (server, dash, pg):
        run = dash.runs["bearing"]
        wait_for(lambda: run.sim and run.sim.t_s >= 2.0, 90, "the bearing did not run")
        for present in (False, True):
            for dark in (False, True):
                dash.sim.command("present", present)
                dash.sim.command("dark", dark)
                t0 = run.sim.t_s
                wait_for(lambda: run.sim.t_s >= t0 + 1.5, 90, "the bearing did not run on")
                close_notices(pg)
                time.sleep(2.0)
                name = f"look-{'present' if present else 'normal'}-{'dark' if dark else 'light'}.png"
                pg.screenshot(path=str(ROOT / "docs" / name))
        # presentation mode with the controls opened from their rail, as for the tour: the plots
        # panel yields, the 3D view keeps its width (app/presentation.py)
        pg.locator('[data-dock-region="right"] [aria-label="Expand column"]').first.click()
        wait_for(lambda: pg.evaluate("() => !!document.querySelector('[data-dock-region=\"right\"] > [data-dock-region-handle]')"),
                 60, "the controls did not open")
        pg.get_by_text("guided tour", exact=True).first.evaluate("e => e.scrollIntoView({block: 'start'})")
        close_notices(pg)
        time.sleep(2.0)
        pg.screenshot(path=str(ROOT / "docs" / "look-present-dark-controls.png"))
    print("wrote docs/look-*.png")
    return 0


if __name__ == "__main__":
    args = sys.argv[1:]
    sys.exit(rotor() if "--rotor" in args else dashboard() if "--dashboard" in args
             else looks() if "--looks" in args else main())
