"""Issue 11 for the whole rotor in a real browser at 1280×720: presentation mode puts two of its
time charts fully in view with 16 px text (the Campbell panel, text and picture taller than the
screen, goes below the charts), and the Campbell picture, scrolled to, shows its text at 16 px."""

from __future__ import annotations

import pytest
from browsers import CEILING_S, open_page, wait_until   # skips the module without Chromium

from app.campbell_job import FONT_PT, IMAGE_DPI
from test_app_teaching_browser import CHARTS_JS, VIEW

TIME_CHARTS = {"Coil currents [A]", "Displacement at bearings A and B [µm]", "Supply power [W]"}

#: the Campbell picture: its shown and natural widths and whether it is fully in view
CAMPBELL_IMG_JS = """() => {
  const el = [...document.querySelectorAll('*')].find(
    e => e.childElementCount === 0 && e.textContent.startsWith('Campbell diagram: mode frequency'));
  let p = el, img = null;
  for (let k = 0; k < 6 && p && !img; k++, p = p.parentElement) img = p.querySelector('img');
  if (!img || !img.naturalWidth) return null;
  const r = img.getBoundingClientRect();
  return {shown: r.width, natural: img.naturalWidth, top: r.top, bottom: r.bottom, left: r.left, right: r.right};
}"""


@pytest.fixture(scope="module")
def rotor_page(live, browser):
    """The rotor shown, its Campbell panel filled (its final size), presentation mode on."""
    server, dash = live
    pg = open_page(browser, server, VIEW)
    dash.sim.command("system", "rotor")
    assert wait_until(lambda: dash.sim.active == "rotor" and "rotor" in dash.views
                      and dash.views["rotor"].stability is not None, timeout=CEILING_S)
    assert wait_until(lambda: dash.views["rotor"].stability.shown_key is not None, timeout=CEILING_S)
    pg.get_by_text("Campbell diagram: mode frequency").first.wait_for(state="attached")
    dash.sim.command("present", True)
    assert wait_until(lambda: dash.presentation.present)
    yield pg
    dash.sim.command("present", False)
    pg.close()


def _in_view(pg) -> list:
    pg.evaluate("() => document.querySelectorAll('*').forEach(e => { if (e.scrollTop) e.scrollTop = 0; })")
    return [c for c in pg.evaluate(CHARTS_JS)
            if c["title"] in TIME_CHARTS and c["top"] >= 0 and c["bottom"] <= VIEW["height"]
            and c["left"] >= 0 and c["right"] <= VIEW["width"] and c["bottom"] - c["top"] > 100]


def test_rotor_presentation_mode_two_time_charts_in_view_with_16px_text(live, rotor_page):
    server, dash = live
    ok = wait_until(lambda: len(_in_view(rotor_page)) >= 2
                    and all(c["title_px"] >= 16 and c["legend_px"] >= 16 for c in _in_view(rotor_page)))
    assert ok, rotor_page.evaluate(CHARTS_JS)
    # tick labels are canvas text: their font is the chart's axis option
    assert all(a["font"].startswith("16px") for p in dash.views["rotor"].time_plots for a in p.handle.axes)


def test_rotor_campbell_picture_text_is_16px_where_it_is_shown(live, rotor_page):
    """Scrolled to, the picture is fully in view at its natural size or smaller (never scaled up),
    and its text (FONT_PT at IMAGE_DPI, scaled as shown) is ≥ 16 px on the screen."""
    rotor_page.get_by_text("Campbell diagram: mode frequency").first.scroll_into_view_if_needed()

    def shown():
        img = rotor_page.evaluate(CAMPBELL_IMG_JS)
        return img if img and img["bottom"] - img["top"] > 0 else None

    assert wait_until(lambda: shown() is not None), rotor_page.evaluate(CAMPBELL_IMG_JS)
    img = shown()
    assert img["shown"] <= img["natural"] + 0.5 and img["right"] <= VIEW["width"], img
    text_px = FONT_PT * IMAGE_DPI / 72.0 * img["shown"] / img["natural"]
    assert text_px >= 16.0, (text_px, img)
