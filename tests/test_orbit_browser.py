"""The plots panel's orbit chart (app/orbit_chart.py) in a real browser at 1280×720: shown 1:1
(its text the size it was drawn at), fully in view once scrolled to, its tick numbers visible
in the screenshot and as tall as 13 px (normal) / 16 px (presentation mode) text — for the
bearing's orbit and the rotor's two (bearings A and B)."""

from __future__ import annotations

import io

import numpy as np
import pytest
from browsers import VIEW_720 as VIEW
from browsers import wait_until   # skips the module without Chromium
from PIL import Image

#: the orbit chart's image (below its label, which starts with ``title``), scrolled into view
ORBIT_JS = """(title) => {
  const img = [...document.querySelectorAll('img')].find(i =>
      (i.parentElement?.parentElement?.textContent || '').startsWith(title));
  if (!img) return null;
  img.scrollIntoView({block: 'center'});
  const r = img.getBoundingClientRect();
  return {natural: [img.naturalWidth, img.naturalHeight], left: r.left, top: r.top, width: r.width,
          height: r.height, label: img.parentElement.parentElement.textContent};
}"""
#: a digit is ≈ 0.73 em tall: at least that of 13 px (normal) or 16 px (presentation) text
DIGIT_PX = {False: 9, True: 11}



@pytest.fixture(scope="module")
def page(page_720):
    """The dashboard's tab at 1280×720 (conftest's, shared with the rotor's browser tests)."""
    return page_720

def ink_rows(shot: np.ndarray, box) -> int:
    """Rows of dark (text) pixels of the screenshot inside a tick label's box (image pixels)."""
    x0, y0, x1, y1 = (int(round(v)) for v in box)
    region = shot[y0:y1 + 1, x0:x1 + 1]
    return int((region.max(axis=2) < 120).any(axis=1).sum())


def readable(page, orbit, big: bool) -> bool:
    """The chart is shown in its look (presentation or normal) at 1:1, fully in the window, and
    every tick number of the view it shows is drawn there, as tall as ``DIGIT_PX`` rows."""
    if orbit.look.font_px < (16 if big else 13) or (orbit.look.font_px >= 16) != big:
        return False
    key, labels = orbit._bg_key, list(orbit.tick_labels)
    shown = page.evaluate(ORBIT_JS, orbit.title)
    if shown is None or shown["natural"] != list(orbit.size) or abs(shown["width"] - orbit.size[0]) > 0.5:
        return False
    if shown["top"] < 0 or shown["top"] + shown["height"] > VIEW["height"] or shown["left"] < 0 \
            or shown["left"] + shown["width"] > VIEW["width"]:
        return False
    clip = {"x": shown["left"], "y": shown["top"], "width": orbit.size[0], "height": orbit.size[1]}
    shot = np.asarray(Image.open(io.BytesIO(page.screenshot(clip=clip))).convert("RGB"))
    if orbit._bg_key != key:        # the view changed meanwhile: look again
        return False
    rows = {t: ink_rows(shot, box) for _, _, t, box in labels}
    readable.seen = rows
    return len(rows) >= 3 and all(r >= DIGIT_PX[big] for r in rows.values())


def charts_readable(page, dash, orbits, big: bool) -> None:
    dash.sim.command("present", big)
    assert wait_until(lambda: dash.presentation.present == big)
    for orbit in orbits:
        ok = wait_until(lambda: readable(page, orbit, big))
        assert ok, (orbit.title, orbit.size, page.evaluate(ORBIT_JS, orbit.title), getattr(readable, "seen", None))
        assert "clearance 150 µm" in page.evaluate(ORBIT_JS, orbit.title)["label"]


def test_the_bearing_orbit_chart_reads_in_both_modes(live, page):
    server, dash = live
    orbit = dash.views["bearing"].orbit
    assert wait_until(lambda: orbit._last is not None and len(orbit._last[0]) > 0)
    charts_readable(page, dash, [orbit], big=True)
    charts_readable(page, dash, [orbit], big=False)


def test_the_rotor_orbit_charts_read_in_both_modes(live, page):
    server, dash = live
    dash.sim.command("system", "rotor")
    assert wait_until(lambda: dash.sim.active == "rotor" and "rotor" in dash.views and dash.runs["rotor"].sim is not None)
    orbits = list(dash.views["rotor"].orbits.values())
    assert wait_until(lambda: all(o._last is not None and len(o._last[0]) > 0 for o in orbits))
    try:
        charts_readable(page, dash, orbits, big=True)
        charts_readable(page, dash, orbits, big=False)
    finally:
        dash.sim.command("present", False)
        dash.sim.command("system", "bearing")
