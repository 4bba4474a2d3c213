"""Issue 22 in a real browser at 1280×720 (a teacher's and a student's walk): what the page shows
after a touchdown is over, how the charts scale, the Bode |S| chart, the gain map, and what is
clipped at this size. Every check reads the page (pixels of the 3D view, chart data through
uPlot's legend, the DOM); every wait polls a condition up to the ceiling."""

from __future__ import annotations

import numpy as np
import pytest
import io

from browsers import canvas_png, open_page, wait_until   # skips the module without Chromium

from maglev_core.bearing.params import SPACE as BEARING

from test_app_browser import legend_samples, set_number, swing

VIEW = {"width": 1280, "height": 720}
#: red pixels of the 3D view below its orbit inset (whose clearance circle is always red): the
#: backup rings drawn in contact colour (≈ 800–1100 px at 1280×720; 0 while levitating with C_g on)
RED_RINGS_PX = 300


OVER_JS = """(title) => {
  const c = [...document.querySelectorAll('.uplot')].find(
      e => e.querySelector('.u-title') && e.querySelector('.u-title').textContent === title);
  const o = c && c.querySelector('.u-over');
  if (!o) return null;
  const r = o.getBoundingClientRect();
  return r.width > 20 && r.height > 20 ? {x: r.left, y: r.top, width: r.width, height: r.height} : null;
}"""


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


def trace_fill(pg, chart_title: str, rgb: tuple[int, int, int]) -> float | None:
    """How much of a chart's plot height the series drawn in ``rgb`` spans (0…1), from a
    screenshot of its plot area: how big its swing looks against the axis. None while not shown."""
    from PIL import Image

    box = pg.evaluate(OVER_JS, chart_title)
    if box is None:
        return None
    a = np.asarray(Image.open(io.BytesIO(pg.screenshot(clip=box))).convert("RGB")).astype(int)
    rows = np.flatnonzero((np.abs(a - np.array(rgb)).sum(axis=2) < 60).any(axis=1))
    return (rows[-1] - rows[0] + 1) / a.shape[0] if rows.size else None


IX_RGB = (0x19, 0x71, 0xC2)     # i_x's stroke, #1971c2 (app/views.py)


def test_coil_current_axis_keeps_the_scale_from_before_rc_then_comes_back(live, page):
    """Point 4: RC switching on collapses the ripple (0.36 → 0.03 A p-p). The chart keeps the
    axis from before for a while (plots.KEEP_S): the plotted ripple then spans a small part of the
    chart, not the whole height it had (main rescaled ±0.2 → ±0.02 A at once: it looked unchanged).
    Later the axis comes back to the data (after a touchdown it stayed at −0.15 A for good)."""
    from app import plots

    server, dash = live
    run = dash.runs["bearing"]
    dash.sim.command("paper_values")
    assert wait_until(lambda: run.sim.values == dash.presets.reference("bearing") and run.sim.t_s > 0.5)
    page.get_by_role("tab", name="plots").click()      # stays there: RC is switched by the queue,
    dash.requests.set_param("bearing", "enable_rc", False)   # as its checkbox does (a tab switch took 10 s)
    assert wait_until(lambda: not run.sim.values["enable_rc"])
    t_off = run.sim.t_s
    assert wait_until(lambda: run.sim.t_s > t_off + 1.0 + plots.KEEP_S)   # RC ramped out, the ripple settled
    big = {}

    def wide_ripple_fills_the_chart() -> bool:
        big["s"] = legend_samples(page, "Coil current [A]", "i_x [A]")
        big["f"] = trace_fill(page, "Coil current [A]", IX_RGB)
        return len(big["s"]) > 20 and swing(big["s"]) > 0.25 and (big["f"] or 0) > 0.5

    assert wait_until(wide_ripple_fills_the_chart, dt=0.2), big
    dash.requests.set_param("bearing", "enable_rc", True)
    assert wait_until(lambda: run.sim.values["enable_rc"])
    t_on = run.sim.t_s
    # paused 0.7 s later (ripple collapsed, RC ramped in): the page then shows that frame at leisure
    # (a loaded page lags the simulation by seconds)
    assert wait_until(lambda: run.sim.t_s > t_on + run.values["switch_ramp_s"] + 0.2)
    dash.sim.command("pause")
    assert wait_until(lambda: not dash.sim.running)
    assert run.sim.t_s < t_on + plots.KEEP_S       # still within the kept seconds
    small = {}

    def small_ripple_looks_small() -> bool:
        small["s"] = legend_samples(page, "Coil current [A]", "i_x [A]")
        small["f"] = trace_fill(page, "Coil current [A]", IX_RGB)
        return len(small["s"]) > 20 and swing(small["s"]) < 0.08 and small["f"] is not None and small["f"] < 0.2

    assert wait_until(small_ripple_looks_small, dt=0.2), f"the collapsed ripple filled the chart: {small}"
    dash.sim.command("run")
    back = {}

    def axis_back_at_the_data() -> bool:
        back["s"] = legend_samples(page, "Coil current [A]", "i_x [A]")
        back["f"] = trace_fill(page, "Coil current [A]", IX_RGB)
        return len(back["s"]) > 20 and swing(back["s"]) < 0.08 and (back["f"] or 0) > 0.3

    assert wait_until(axis_back_at_the_data, dt=0.2), back
