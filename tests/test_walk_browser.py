"""Issue 22 in a real browser at 1280×720 (a teacher's and a student's walk): what the page shows
after a touchdown is over, how the charts scale, the Bode |S| chart, the gain map, and what is
clipped at this size. Every check reads the page (pixels of the 3D view, chart data through
uPlot's legend, the DOM); every wait polls a condition up to the ceiling."""

from __future__ import annotations

import numpy as np
import pytest
import io

from browsers import VIEW_720 as VIEW, canvas_png, red_px, wait_until   # skips the module without Chromium

from maglev_core.bearing.params import SPACE as BEARING

from test_app_browser import legend_samples, set_number, swing

#: red pixels of the 3D view below its orbit inset (whose clearance circle is always red): the
#: backup rings drawn in contact colour (≈ 500–800 px at 1280×720; 0 while levitating with C_g on)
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
def page(page_720):
    return page_720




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


CHART_JS = """(title) => {
  const c = [...document.querySelectorAll('.uplot')].find(
      e => e.querySelector('.u-title') && e.querySelector('.u-title').textContent === title);
  if (!c) return null;
  const box = e => { const r = e.getBoundingClientRect(); return {x: r.left, y: r.top, width: r.width, height: r.height}; };
  const markers = [...c.querySelectorAll('.u-series')].slice(1).map(s => {
      const m = s.querySelector('.u-marker'); return m ? getComputedStyle(m).borderColor : null; });
  return {chart: box(c), over: box(c.querySelector('.u-over')), title: box(c.querySelector('.u-title')), markers};
}"""


def _rgb(css: str) -> tuple[int, int, int]:
    return tuple(int(float(v)) for v in css[css.index("(") + 1:css.index(")")].split(",")[:3])


def chart_shot(pg, title: str):
    """A chart's boxes and legend colours (CHART_JS) and a screenshot of it (RGB, chart pixels)."""
    from PIL import Image

    info = pg.evaluate(CHART_JS, title)
    if info is None or info["over"]["height"] < 20:
        return None, None
    shot = pg.screenshot(clip=info["chart"])
    return info, np.asarray(Image.open(io.BytesIO(shot)).convert("RGB")).astype(int)


def _rows_of(a: np.ndarray, rgb, x0: int, x1: int, y0: int, y1: int, min_px: int = 8) -> np.ndarray:
    near = (np.abs(a[y0:y1, x0:x1] - np.array(rgb)).sum(axis=2) < 50).sum(axis=1)
    return y0 + np.flatnonzero(near >= min_px)


def test_sensitivity_chart_zone_lines_apart_labelled_ticked_and_distinct(live, page):
    """Point 6: in the Bode / ISO tab the |S| chart's ISO 14839-3 lines (9.5 / 12 / 14 dB) are
    ≥ 10 px apart and each has a label beside it on the chart (right of the plot), the left axis
    has a label at 10 dB (between 0 and 20), the legend's colours differ, and nothing of a series
    is drawn over the title (main: lines 3–4 px apart at the top edge, no labels, ticks −20/0,
    |S| and zone C|D both orange)."""
    from app.bode_panel import ZONE_COLORS
    from maglev_core.analysis.common import ZONES

    server, dash = live
    dash.sim.command("paper_values")
    page.get_by_role("tab", name="Bode / ISO").click()
    page.get_by_text("ISO 14839-3:").first.wait_for()
    title = "Sensitivity |S(jω)| with ISO 14839-3 zone limits"
    page.get_by_text(title).first.scroll_into_view_if_needed()
    got = {}

    def lines_drawn() -> bool:
        info, a = chart_shot(page, title)
        if info is None:
            return False
        ox = int(info["over"]["x"] - info["chart"]["x"])
        oy = int(info["over"]["y"] - info["chart"]["y"])
        ow, oh = int(info["over"]["width"]), int(info["over"]["height"])
        rows = [_rows_of(a, tuple(int(c[k:k + 2], 16) for k in (1, 3, 5)), ox, ox + ow, oy, oy + oh)
                for c in ZONE_COLORS]
        got.update(info=info, a=a, rows=rows, o=(ox, oy, ow, oh))
        return all(r.size for r in rows)

    assert wait_until(lines_drawn, dt=0.3), got.get("info")
    info, a, (ox, oy, ow, oh) = got["info"], got["a"], got["o"]
    y = [float(np.median(r)) for r in got["rows"]]            # A|B 9.5, B|C 12, C|D 14 dB
    assert y[0] > y[1] > y[2], y                               # higher dB higher up
    assert min(y[0] - y[1], y[1] - y[2]) >= 10.0, f"zone lines {y} px: closer than 10 px"

    def dark_rows(x0: int, x1: int) -> np.ndarray:
        return np.flatnonzero((a[:, x0:x1].sum(axis=2) < 300).sum(axis=1) >= 2)

    right = dark_rows(ox + ow + 6, a.shape[1])                 # text right of the plot
    for yk, (zone, lim) in zip(y, ZONES):
        assert np.any(np.abs(right - yk) <= 5), f"no label beside the {lim} dB line (zone {zone}'s limit)"
    px_per_db = (y[0] - y[2]) / (ZONES[2][1] - ZONES[0][1])
    y10 = y[0] + (ZONES[0][1] - 10.0) * px_per_db              # where 10 dB is on the plot
    left = dark_rows(0, ox - 10)                               # the left axis' numbers
    assert np.any(np.abs(left - y10) <= 4), "no tick label at 10 dB between 0 and 20 dB"
    colors = [_rgb(m) for m in info["markers"] if m]
    assert len(colors) >= 4
    for i in range(len(colors)):
        for j in range(i + 1, len(colors)):
            assert sum(abs(p - q) for p, q in zip(colors[i], colors[j])) >= 80, (i, j, colors)
    top = int(info["title"]["y"] - info["chart"]["y"])
    band = a[max(0, top - 2):oy]                                # the title and the space down to the plot
    for c in set(colors):
        assert int((np.abs(band - np.array(c)).sum(axis=2) < 40).sum()) == 0, f"a dot of {c} over the plot"


#: the picture as the page shows it, drawn onto a canvas (the page's Content-Security-Policy has no
#: blob: in connect-src, so fetch(img.src) is refused: 'Failed to fetch')
IMG_JS = """([w, h]) => {
  const img = [...document.querySelectorAll('img')].find(i => i.complete && i.naturalWidth === w && i.naturalHeight === h);
  if (!img) return null;
  const c = document.createElement('canvas');
  c.width = w; c.height = h;
  c.getContext('2d').drawImage(img, 0, 0);
  return {png: c.toDataURL('image/png').split(',')[1]};
}"""


def test_gain_map_findable_with_axes_colour_bar_a_robust_scale_and_rounded_inputs(live, page):
    """Point 7: the parameter map has its own tab (its button in view at 1280×720, not at the
    bottom of a 3000 px column); its picture has tick labels left of and below the grid and a
    colour bar right of it; the stable cells use the scale (not 95 % one colour); "go to the best
    point" writes numbers rounded to the parameter's resolution ("604", not "604.1666666666666")."""
    import base64

    from PIL import Image

    from maglev_core.sweep import heatmap

    server, dash = live
    run = dash.runs["bearing"]
    dash.sim.command("paper_values")
    assert wait_until(lambda: run.sim.values == dash.presets.reference("bearing"))
    dash.map.n = 9                               # 81 runs: the picture, not the speed (benchmarks/)
    page.get_by_role("tab", name="parameter map").click()
    button = page.get_by_role("button", name="compute map")
    button.wait_for(state="visible")
    box = button.bounding_box()
    assert box is not None and box["y"] + box["height"] <= VIEW["height"], box   # in view without scrolling
    page.get_by_text("coil current peak-to-peak at the end [A]").count()      # (the option list is the dropdown's)
    dash.map.metric.value = "coil current peak-to-peak at the end [A]"
    button.click()
    page.get_by_text("runs in").first.wait_for()
    got = {}

    def picture() -> bool:
        got["i"] = page.evaluate(IMG_JS, [round(w * heatmap.LIVE_DPI) for w in heatmap.LIVE_INCHES])
        return got["i"] is not None
    assert wait_until(picture, dt=0.3), got
    raw = base64.b64decode(got["i"]["png"])    # the picture the page shows, as it got it
    a = np.asarray(Image.open(io.BytesIO(raw)).convert("RGB")).astype(int)
    c0, c1, r0, r1 = dash.map.worker.picture[1]         # the grid's first and last cell centres
    cell = (c1 - c0) / (dash.map.n - 1)
    left, right = int(c0 - cell / 2), int(c1 + cell / 2)
    top, bottom = int(r1 - cell / 2), int(r0 + cell / 2)
    dark = a.sum(axis=2) < 200
    assert dark[top:bottom, :left - 4].sum() > 50, "no y tick labels left of the grid"
    assert dark[bottom + 4:, left:right].sum() > 50, "no x tick labels below the grid"
    strip = a[top:bottom, right + 8:right + 40]
    assert len({tuple(p) for p in strip.reshape(-1, 3)[::7]}) > 30, "no colour bar right of the grid"
    centres = [tuple(a[int(r0 + (r1 - r0) * j / (dash.map.n - 1)), int(c0 + (c1 - c0) * i / (dash.map.n - 1))])
               for j in range(dash.map.n) for i in range(dash.map.n)]
    res = dash.map.worker.result
    stable = [c for c, ok in zip(centres, res.ok.ravel()) if ok]
    most = max(stable.count(c) for c in set(stable))
    assert most < 0.6 * len(stable), f"{most} of {len(stable)} stable cells one colour"
    best = page.get_by_role("button", name="go to the best point")
    assert wait_until(lambda: best.is_enabled())
    best.click()
    want = res.point(*res.best())
    assert wait_until(lambda: all(run.values[k] == v for k, v in want.items()))
    page.get_by_role("tab", name="controls").click()
    from test_app_browser import number_input
    for k in want:
        shown = number_input(page, BEARING[k].label).input_value()
        assert float(shown) == want[k] and len(shown) <= 6, (k, shown)


def _ink_at_edges(a: np.ndarray, px: int = 3) -> tuple[int, int]:
    """Pixels of a drawing (not the 3D view's white background) in its leftmost and rightmost
    ``px`` columns: a label, circle or frame running out of the view under a panel."""
    ink = np.abs(a - 255).sum(axis=2) > 90
    return int(ink[:, :px].sum()), int(ink[:, -px:].sum())


def test_nothing_of_the_3d_view_runs_under_the_panels_and_no_notice_covers_it(live, page):
    """Point 9 at 1280×720: no inset, label or circle of the bearing's or the rotor's 3D view
    touches the view's left or right edge (main: the rotor's bearing-B circle and label, the
    bearing's detail frame ran under the controls panel), and viser's software-WebGL notice is
    closed at once (main: it covered the orbit label for 6 s), its note left at the bottom."""
    from app.software_gl import NOTE

    server, dash = live
    seen = page.evaluate("() => [window.__maglevNoticeSeen, window.__maglevNoticeClosed]")
    if seen[0] is not None:                             # software WebGL (as in CI): the notice came
        assert seen[1] is not None and seen[1] - seen[0] <= 1000, seen
        page.get_by_text(NOTE).first.wait_for()
    for machine in ("bearing", "rotor"):
        dash.sim.command("system", machine)
        assert wait_until(lambda: dash.sim.active == machine and dash.runs[machine].sim is not None)
        dash.sim.command("paper_values")
        assert wait_until(lambda: dash.runs[machine].sim.t_s > 1.0)
        edges = {}

        def clear_edges() -> bool:
            edges["px"] = _ink_at_edges(canvas_png(page))
            return edges["px"] == (0, 0)
        assert wait_until(clear_edges, dt=0.5), (machine, edges)


def test_campbell_picture_text_is_12px_in_normal_mode(live, page):
    """Point 8: in normal mode at 1280×720 the Campbell picture is shown ≈ 360 px wide; its text
    (FONT_PT at IMAGE_DPI, scaled as shown) is ≥ 12 px there (main: 8 pt, ≈ 9 px), and its legend
    is below the axes (campbell_job: outside the data)."""
    from app.campbell_job import FONT_PT, IMAGE_DPI

    from test_rotor_present_browser import CAMPBELL_IMG_JS

    server, dash = live
    dash.sim.command("present", False)
    dash.sim.command("system", "rotor")
    assert wait_until(lambda: dash.sim.active == "rotor" and "rotor" in dash.views
                      and dash.views["rotor"].stability is not None
                      and dash.views["rotor"].stability.shown_key is not None)
    page.get_by_role("tab", name="plots").click()
    page.get_by_text("Campbell diagram: mode frequency").first.scroll_into_view_if_needed()
    got = {}

    def shown() -> bool:
        got["img"] = page.evaluate(CAMPBELL_IMG_JS)
        return bool(got["img"]) and got["img"]["shown"] > 100
    assert wait_until(shown, dt=0.3), got
    img = got["img"]
    text_px = FONT_PT * IMAGE_DPI / 72.0 * img["shown"] / img["natural"]
    assert text_px >= 12.0, (text_px, img)
