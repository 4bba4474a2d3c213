"""Issue 22 in a real browser at 1280×720 (a teacher's and a student's walk): what the page shows
after a touchdown is over, how the charts scale, the Bode |S| chart, the gain map, and what is
clipped at this size. Every check reads the page (pixels of the 3D view, chart data through
uPlot's legend, the DOM); every wait polls a condition up to the ceiling."""

from __future__ import annotations

import numpy as np
import pytest
from browsers import canvas_png, open_page, wait_until   # skips the module without Chromium

from maglev_core.bearing.params import SPACE as BEARING

from test_app_browser import set_number

VIEW = {"width": 1280, "height": 720}
#: red pixels of the 3D view below its orbit inset (whose clearance circle is always red): the
#: backup rings drawn in contact colour (≈ 800–1100 px at 1280×720; 0 while levitating with C_g on)
RED_RINGS_PX = 300


@pytest.fixture(scope="module")
def page(live, browser):
    server, dash = live
    pg = open_page(browser, server, VIEW)
    yield pg
    pg.close()


def red_px(pg) -> int:
    """Strongly red pixels in the 3D view's lower two thirds (the rotor, coils and backup rings;
    above them the orbit inset's red clearance circle)."""
    a = canvas_png(pg)
    a = a[a.shape[0] // 3:]
    return int(((a[..., 0] - a[..., 1] > 80) & (a[..., 0] - a[..., 2] > 80)).sum())


def contact_within(run, seconds: float) -> bool:
    n = int(round(seconds / run.sim.dt_s))
    return bool(np.any(run.buffer.latest(n)["contact"] > 0))


def test_backup_rings_are_red_while_in_contact_and_grey_once_it_is_over(live, page):
    """Point 1: the scene colours by the present contact, not the status's contact-so-far.
    k_p = 0 drops the rotor onto its backup bearings (rings red); k_p back to 0.4 lifts it off by
    itself (lift-off logic): the rings turn grey again, with no reset."""
    server, dash = live
    run = dash.runs["bearing"]
    dash.sim.command("paper_values")
    assert wait_until(lambda: run.sim.values == dash.presets.reference("bearing") and run.sim.t_s > 1.0
                      and not contact_within(run, 0.5))
    assert wait_until(lambda: red_px(page) < RED_RINGS_PX // 3, dt=0.3)
    page.get_by_role("tab", name="controls").click()
    set_number(page, BEARING["kp"].label, 0)
    assert wait_until(lambda: run.sim.status().get("touchdown") and contact_within(run, 0.3))
    assert wait_until(lambda: red_px(page) > RED_RINGS_PX, dt=0.3)
    set_number(page, BEARING["kp"].label, 0.4)
    assert wait_until(lambda: run.sim.values["kp"] == 0.4 and not contact_within(run, 0.5))
    assert run.sim.status()["touchdown"]            # the touchdown so far is still on record
    assert wait_until(lambda: red_px(page) < RED_RINGS_PX // 3, dt=0.3), "the rings stayed red"
