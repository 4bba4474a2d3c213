"""Issue 12 in a real browser at 1280×720: a user picks the whole rotor in the machine list, sees
the Campbell panel and the two orbits, and a change of speed or gimbal rate changes them (and the
rotor's axis in the 3D view)."""

from __future__ import annotations

import re

import numpy as np
import pytest
from browsers import CEILING_MS, changed_px, settled_canvas, wait_until   # skips without Chromium

from app.scene_rotor import RotorFrame
from maglev_core.rotor.params import SPACE as ROTOR

from test_app_browser import set_number

#: the rotor itself at ×60 (305 px measured at 1280×720, load 20; ~0 when the rotor is not drawn tilted)
ONLY_AT_60_PX = 100
IMG_SRC_JS = """(label) => {
  const el = [...document.querySelectorAll('*')].find(e => e.childElementCount === 0 && e.textContent.startsWith(label));
  if (!el) return null;
  let p = el;
  for (let k = 0; k < 6 && p; k++, p = p.parentElement) {
    const img = p.querySelector('img');
    if (img) return img.src.length + ':' + img.src.slice(-64);
  }
  return null;
}"""


@pytest.fixture(scope="module")
def page(page_720):
    return page_720


def _image(pg, label: str) -> str | None:
    return pg.evaluate(IMG_SRC_JS, label)


def test_pick_the_rotor_see_campbell_and_two_orbits_that_follow_speed_and_gimbal(live, page):
    server, dash = live
    box = page.get_by_role("textbox", name="machine")        # the machine list, as a user picks from it
    (box if box.count() else page.get_by_label("machine")).first.click()
    page.get_by_role("option", name="rotor", exact=True).click()
    assert wait_until(lambda: dash.sim.active == "rotor" and dash.runs["rotor"].sim is not None)
    page.get_by_text(re.compile(r"\*\*rotor\*\*|rotor · t = .* · running")).first.wait_for(timeout=CEILING_MS)
    # the Campbell panel: its picture and what it says at the set speed
    page.get_by_text(re.compile(r"stable at 200 Hz")).first.wait_for(timeout=CEILING_MS)
    page.get_by_text(re.compile(r"on the grid: 0–13\d Hz, 29\d–400 Hz")).first.wait_for(timeout=CEILING_MS)
    assert wait_until(lambda: _image(page, "Campbell diagram: mode frequency") is not None)
    campbell0 = _image(page, "Campbell diagram: mode frequency")
    # the two orbits (plots) and their 3D insets
    for end in "AB":
        page.get_by_text(f"Orbit at bearing {end}", exact=False).first.wait_for(timeout=CEILING_MS)
    page.get_by_text("tilt x / y (mean)").first.wait_for(timeout=CEILING_MS)   # the figures (3D labels are canvas text)
    # the speed: the Campbell marker moves and the verdict follows
    page.get_by_role("tab", name="controls").click()
    set_number(page, ROTOR["speed_hz"].label, 260)
    assert wait_until(lambda: dash.runs["rotor"].values["speed_hz"] == 260.0)
    page.get_by_text(re.compile(r"stable at 260 Hz")).first.wait_for(timeout=CEILING_MS)
    assert wait_until(lambda: _image(page, "Campbell diagram: mode frequency") != campbell0)
    # the gimbal rate: the rotor tilts (A and B part); the orbits and the axis' side view follow
    orbits0 = {e: _image(page, f"Orbit at bearing {e}") for e in "AB"}
    set_number(page, ROTOR["gimbal_rate_deg_s"].label, 2.86)   # 5.73 deg/s: 16 N·m at 260 Hz touches down
    assert wait_until(lambda: dash.runs["rotor"].values["gimbal_rate_deg_s"] == 2.86)
    page.get_by_text(re.compile(r"^−\d{3} µrad /")).first.wait_for(timeout=CEILING_MS)   # tilt x in the figures
    assert wait_until(lambda: all(_image(page, f"Orbit at bearing {e}") != orbits0[e] for e in "AB"))
    view = dash.views["rotor"]
    assert wait_until(lambda: view.scene.tilt.ends_um["x"][0] - view.scene.tilt.ends_um["x"][1] > 40.0)


def test_3d_view_pixels_show_the_tilt(live, page):
    """At the default camera, with the simulation stopped (nothing else moves): the tilt of the
    gimbal step (A +30 µm, B −30 µm in x) changes a measurable region — the axis' side view at the
    default exaggeration, and the rotor itself at ×60 (pixels the ×60 tilt changes that the
    default one does not: the side view and the labels change alike at both)."""
    server, dash = live
    dash.sim.stop()      # the last test of the module: nothing else writes the scene from here on
    assert wait_until(lambda: not dash.sim.is_alive())
    scene = dash.views["rotor"].scene

    def show(xa, xb, exaggeration, previous=None):
        """Draw the pose; the canvas once it has settled on a picture other than ``previous``
        (the pose has arrived and software WebGL has rendered it)."""
        scene.exaggeration = exaggeration
        frame = RotorFrame(xa, 60.5, xb, 60.5, (0.0, 0.0, 0.0, 0.0), 0.0, False)
        window = {"x_a_um": np.full(4, xa), "y_a_um": np.full(4, 60.5), "x_b_um": np.full(4, xb),
                  "y_b_um": np.full(4, 60.5)}
        with server.atomic():
            scene.update(frame)
            scene.update_orbits(window)
        return settled_canvas(page, previous)

    def tilt_mask(exaggeration) -> np.ndarray:
        """Pixels the tilt changes at one exaggeration: flat, tilted, flat again; kept only when
        the second flat matches the first (so the first shot was of this pose, not of the live
        run or the other exaggeration still on screen, and nothing else changed meanwhile);
        else once more."""
        flat = show(60.5, 60.5, exaggeration)
        for _ in range(4):
            tilted = show(90.5, 30.5, exaggeration, flat)
            again = show(60.5, 60.5, exaggeration, tilted)
            d, noise = changed_px(flat, tilted), changed_px(flat, again)
            if noise <= max(50, d // 10):
                return np.abs(flat - tilted).sum(axis=2) > 60
            print(f"×{exaggeration:g}: the flat pose changed by {noise} px between shots; again")
            flat = again
        raise AssertionError(f"the 3D view did not come back to the same flat pose at ×{exaggeration:g}")

    ex = scene.default_exaggeration
    m_default = tilt_mask(ex)
    m_60 = tilt_mask(60.0)
    d_default, d_60, only_60 = int(m_default.sum()), int(m_60.sum()), int((m_60 & ~m_default).sum())
    print(f"3D pixels changed by the tilt: {d_default} at ×{ex:g}, {d_60} at ×60, {only_60} of them only at ×60")
    assert d_default > 150 and only_60 > ONLY_AT_60_PX
