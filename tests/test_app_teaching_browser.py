"""Issue 11 in a real browser at 1280×720 (a projector): start-up state, presentation mode,
labels, compare runs, the Bode / ISO view, save / load setup, and pixels of the 3D view."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from browsers import (CEILING_MS, CEILING_S, RUNNING, changed_px, live_server, open_page, settled_canvas,  # skips
                      wait_until)   # the module without Chromium

from app.geometry import DEFAULT_CAMERA, TABLE_CAMERA
from app.scene_bearing import BearingFrame
from maglev_core.bearing.params import SPACE as BEARING
from maglev_core.presets import load_preset
from maglev_core.table.params import SPACE as TABLE

from test_app_browser import set_number

ROOT = Path(__file__).resolve().parents[1]
VIEW = {"width": 1280, "height": 720}
SNAKE = re.compile(r"^[a-z]{2,}_[A-Za-z0-9_]+( \[.*\])?$")


SPLASH_JS = """() => {
  const fcp = performance.getEntriesByType('paint').find(e => e.name === 'first-contentful-paint');
  const s = document.getElementById('maglev-splash');
  return {fcp: fcp ? fcp.startTime : null, gone: window.__maglevSplashGone ?? null,
          splash: s ? s.textContent : null, title: document.title,
          root: document.getElementById('root').textContent};
}"""


def test_title_and_starting_state_before_the_simulator_exists(browser):
    """The page shows the title and "starting the simulator…" while the models are still
    loading: ``on_listening`` runs before the Dashboard is built, and it waits for the page.
    Its first paint is the splash (title and state in the served HTML, app/startup.py), not
    viser's default panel; the splash gives way to viser's own panel once that shows the title."""
    seen: dict = {}
    page = browser.new_page(viewport=VIEW)

    def listening(server):
        t0 = time.perf_counter()
        page.goto(f"http://127.0.0.1:{server.get_port()}/")
        page.get_by_text("Maglev Lab").first.wait_for(timeout=CEILING_MS)
        page.get_by_text("starting the simulator…").first.wait_for(timeout=CEILING_MS)
        seen["seconds"] = time.perf_counter() - t0    # the benchmark reports the speed figure
        seen["dashboard_built"] = "dash" in seen
        seen["early"] = page.evaluate(SPLASH_JS)

    with live_server(on_listening=listening) as (server, dash):
        seen["dash"] = dash
        try:
            assert seen["dashboard_built"] is False and seen["seconds"] > 0
            early = seen["early"]
            assert early["title"] == "Maglev Lab"
            # painted with the splash on the page: title and starting state, nothing of viser's defaults
            assert early["fcp"] is not None and (early["gone"] is None or early["gone"] > early["fcp"])
            if early["splash"] is not None:
                assert "Maglev Lab" in early["splash"] and "starting the simulator…" in early["splash"]
            assert "ws://" not in early["root"] and "Share" not in early["root"]
            page.get_by_text(RUNNING).first.wait_for(timeout=CEILING_MS)
            late = page.evaluate(SPLASH_JS)
            assert late["splash"] is None and late["gone"] is not None and "Maglev Lab" in late["root"]
            # a page opened now says the simulator runs, not that it is starting
            fresh_page = browser.new_page(viewport=VIEW)
            try:
                fresh_page.goto(f"http://127.0.0.1:{server.get_port()}/")
                text = fresh_page.evaluate(SPLASH_JS)
                assert text["splash"] is None or ("starting" not in text["splash"]
                                                  and "loading the page" in text["splash"])
            finally:
                fresh_page.close()
        finally:
            page.close()


@pytest.fixture(scope="module")
def page(live, browser):
    server, dash = live
    pg = open_page(browser, server, VIEW, accept_downloads=True)
    yield pg
    pg.close()


@pytest.fixture()
def fresh(live, page):
    server, dash = live
    dash.sim.command("present", False)
    dash.sim.command("clear_reference")
    dash.sim.command("paper_values")
    assert wait_until(lambda: dash.runs["bearing"].sim.values == dash.presets.reference("bearing"))
    page.get_by_role("tab", name="controls").click()
    page.get_by_role("tab", name="plots").click()
    return page


CHARTS_JS = """() => [...document.querySelectorAll('.uplot')].map(c => {
  const r = c.getBoundingClientRect(), t = c.querySelector('.u-title'), l = c.querySelector('.u-legend');
  return {title: t && t.textContent, top: r.top, bottom: r.bottom, left: r.left, right: r.right,
          title_px: t ? parseFloat(getComputedStyle(t).fontSize) : 0,
          legend_px: l ? parseFloat(getComputedStyle(l).fontSize) : 0};
})"""


#: every visible text of the plots panel (viser docks it left) outside the charts, with its font size
PANEL_TEXT_JS = """() => { const out = [], region = document.querySelector('[data-dock-region="left"]');
  const w = document.createTreeWalker(region, NodeFilter.SHOW_TEXT);
  while (w.nextNode()) { const n = w.currentNode, t = n.textContent.trim(), e = n.parentElement;
    if (!t || e.closest('.uplot')) continue;
    const r = e.getBoundingClientRect();
    if (r.width === 0 || r.bottom < 0 || r.top > innerHeight) continue;
    out.push({text: t, px: parseFloat(getComputedStyle(e).fontSize)}); }
  return out; }"""


def test_presentation_mode_two_charts_in_view_with_16px_text(live, fresh):
    server, dash = live
    fresh.get_by_text("presentation mode", exact=True).first.click()
    assert wait_until(lambda: dash.presentation.present)

    def in_view():
        fresh.evaluate("() => document.querySelectorAll('*').forEach(e => { if (e.scrollTop) e.scrollTop = 0; })")
        return [c for c in fresh.evaluate(CHARTS_JS)
                if c["top"] >= 0 and c["bottom"] <= VIEW["height"] and c["left"] >= 0 and c["right"] <= VIEW["width"]
                and c["bottom"] - c["top"] > 100]

    ok = wait_until(lambda: len(in_view()) >= 2 and all(c["title_px"] >= 16 for c in in_view()), timeout=CEILING_S)
    assert ok, fresh.evaluate(CHARTS_JS)
    charts = in_view()
    assert all(c["legend_px"] >= 16 and c["title_px"] >= 16 for c in charts), charts
    # the plots panel's own text (tab names, the compare-runs row, the figures) is as large:
    # at viser's sizes (11-13 px) it cannot be read from the back of a room
    names = {"plots", "Bode / ISO", "compare runs", "hold as reference", "clear reference"}
    assert wait_until(lambda: not _small_text(fresh) and names <= {t["text"] for t in fresh.evaluate(PANEL_TEXT_JS)}), \
        fresh.evaluate(PANEL_TEXT_JS)
    # a held reference keeps two charts in view: its figures go below the charts with the live ones
    fresh.get_by_role("button", name="hold as reference").click()
    fresh.get_by_text(re.compile(r"^Reference")).first.wait_for(state="attached", timeout=CEILING_MS)
    assert wait_until(lambda: len(in_view()) >= 2), fresh.evaluate(CHARTS_JS)
    dash.sim.command("clear_reference")
    # tick labels are canvas text: their font is the chart's axis option (16 px in this mode)
    assert all(a["font"].startswith("16px") for p in dash.views["bearing"].time_plots for a in p.handle.axes)
    # the dark theme is one click on the main panel (not under viser's dev settings)
    dash.sim.command("present", False)
    assert wait_until(lambda: not dash.presentation.present)
    fresh.get_by_text("dark theme", exact=True).first.click()
    assert wait_until(lambda: fresh.evaluate(
        "() => document.documentElement.getAttribute('data-mantine-color-scheme')") == "dark", timeout=CEILING_S)
    dash.sim.command("dark", False)


def _small_text(pg) -> list:
    """The plots panel's texts (outside the charts) in a font under 16 px."""
    return [t for t in pg.evaluate(PANEL_TEXT_JS) if t["px"] < 16]


#: the status line's copy in the plots panel: its text, whether it is in view, its font size
STATUS_JS = """(pattern) => { const region = document.querySelector('[data-dock-region="left"]');
  const re = new RegExp(pattern), w = document.createTreeWalker(region, NodeFilter.SHOW_TEXT);
  while (w.nextNode()) { const e = w.currentNode.parentElement, r = e.getBoundingClientRect();
    if (!re.test(w.currentNode.textContent) || r.width === 0) continue;
    return {text: w.currentNode.textContent, px: parseFloat(getComputedStyle(e).fontSize),
            in_view: r.top >= 0 && r.bottom <= innerHeight && r.left >= 0 && r.right <= innerWidth}; }
  return null; }"""


def test_presentation_mode_shows_the_status_and_the_touchdown_banner_above_the_charts(live, fresh):
    """The controls are folded in presentation mode: the status line (running / paused) and the
    touchdown banner are shown at the top of the plots panel, large, with two charts still in view."""
    server, dash = live
    dash.sim.command("present", True)
    assert wait_until(lambda: dash.presentation.present)

    def status(pattern):
        fresh.evaluate("() => document.querySelectorAll('*').forEach(e => { if (e.scrollTop) e.scrollTop = 0; })")
        return fresh.evaluate(STATUS_JS, pattern)

    def shown(pattern):
        s = status(pattern)
        return s is not None and s["in_view"] and s["px"] >= 16

    assert wait_until(lambda: shown(r"running")), status(r"running")
    dash.sim.command("pause")
    assert wait_until(lambda: shown(r"paused")), status(r"paused")
    dash.sim.command("run")
    # unstable gains (k_g far beyond its limit, no lift-off logic): the rotor stays down
    dash.requests.set_param("bearing", "liftoff_logic", False)
    dash.requests.set_param("bearing", "kg", 3000.0)
    assert wait_until(lambda: shown(r"^TOUCHDOWN$")), status(r"TOUCH")
    assert wait_until(lambda: "since t = " in (fresh.evaluate(STATUS_JS, r"since t = ") or {"text": ""})["text"])
    assert wait_until(lambda: len([c for c in fresh.evaluate(CHARTS_JS) if c["top"] >= 0
                                   and c["bottom"] <= VIEW["height"] and c["bottom"] - c["top"] > 100]) >= 2), \
        fresh.evaluate(CHARTS_JS)
    assert wait_until(lambda: not _small_text(fresh)), _small_text(fresh)
    dash.sim.command("paper_values")
    dash.sim.command("present", False)
    assert wait_until(lambda: not dash.presentation.present and status(r"TOUCHDOWN|running") is None)


def test_labels_contain_no_raw_snake_case_names(live, fresh):
    fresh.get_by_role("tab", name="controls").click()
    for name in ("kp", "kg", "enable_cg", "speed_hz", "unbalance_um"):   # the controls are drawn: read them
        fresh.get_by_text(BEARING[name].label, exact=True).first.wait_for(state="attached", timeout=CEILING_MS)
    help_line = fresh.get_by_text(re.compile(r"^PID proportional gain k_p")).first   # help visible, no hover
    help_line.wait_for(state="visible", timeout=CEILING_MS)
    texts = set(fresh.evaluate("""() => { const out = [];
        const w = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
        while (w.nextNode()) { const t = w.currentNode.textContent.trim(); if (t) out.push(t); }
        return out; }"""))
    names = {p.name for p in BEARING} | {p.name for p in TABLE}
    assert not [t for t in texts if t in names or SNAKE.match(t)]
    for name in sorted(names):      # no identifier as a whole label (text split over nodes too)
        assert fresh.get_by_text(name, exact=True).count() == 0, name


def _legend_labels(pg, title):
    return pg.evaluate("""(title) => { const c = [...document.querySelectorAll('.uplot')].find(
        c => c.querySelector('.u-title') && c.querySelector('.u-title').textContent === title);
        return c ? [...c.querySelectorAll('.u-series .u-label')].map(e => e.textContent) : null; }""", title)


def test_reference_trace_stays_after_a_gain_change(live, fresh):
    server, dash = live
    fresh.get_by_role("button", name="hold as reference").click()
    assert wait_until(lambda: "i_x [A] ref" in (_legend_labels(fresh, "Coil current [A]") or []))
    fresh.get_by_role("tab", name="controls").click()
    set_number(fresh, BEARING["kp"].label, 0.6)
    assert wait_until(lambda: dash.runs["bearing"].sim.values["kp"] == 0.6)
    fresh.get_by_role("tab", name="plots").click()
    f0 = dash.sim.frames
    assert wait_until(lambda: dash.sim.frames > f0 + 30)
    # still there 30 frames on (polled: the page may be mid-redraw of a chart when it is read;
    # a reference dropped by the gain change would never come back and fail this wait)
    assert wait_until(lambda: "i_x [A] ref" in (_legend_labels(fresh, "Coil current [A]") or []))
    assert wait_until(lambda: fresh.get_by_text("Reference", exact=False).first.is_visible())
    # every chart is drawn at the panel's width again after the series change (viser's uPlot
    # sometimes left one at its legend's width, 40-80 px; MachineView.relayout_charts)
    assert wait_until(lambda: _chart_widths_ok(fresh)), fresh.evaluate(CHARTS_JS)
    fresh.get_by_role("button", name="clear reference").click()
    assert wait_until(lambda: "i_x [A] ref" not in (_legend_labels(fresh, "Coil current [A]") or ["i_x [A] ref"]))
    assert wait_until(lambda: _chart_widths_ok(fresh)), fresh.evaluate(CHARTS_JS)


def _chart_widths_ok(pg) -> bool:
    """Every shown chart's drawing is as wide as its box (not a narrow column of title and legend)."""
    return all(w["chart"] > 0.9 * w["box"] for w in pg.evaluate("""() => [...document.querySelectorAll('.uplot')]
        .filter(c => c.offsetParent !== null)
        .map(c => ({chart: c.getBoundingClientRect().width,
                    box: c.closest('.uplot-container').getBoundingClientRect().width}))"""))


def _peak_text(pg):
    cell = pg.get_by_text("peak of |S|", exact=True).first
    return cell.locator("xpath=following-sibling::td[1]").text_content()


def _iso_text(pg) -> str:
    return pg.get_by_text(re.compile("ISO 14839-3: ")).first.text_content()


def test_bode_iso_view_changes_when_kp_changes(live, fresh):
    """The view is read once it shows the paper values (k_p 0.4: zone C; it may still show the
    previous test's k_p 0.6 for a while), then it follows k_p 0.8 (zone D, another |S| peak)."""
    server, dash = live
    fresh.get_by_role("tab", name="Bode / ISO").click()
    fresh.get_by_text("peak of |S|", exact=True).first.wait_for(timeout=CEILING_MS)
    assert wait_until(lambda: "zone C" in _iso_text(fresh)), _iso_text(fresh)
    before = _peak_text(fresh)
    assert wait_until(lambda: (_legend_labels(fresh, "Sensitivity |S(jω)| with ISO 14839-3 zone limits")
                               or ["", "", ""])[2].startswith("zone A|B"))
    fresh.get_by_role("tab", name="controls").click()
    set_number(fresh, BEARING["kp"].label, 0.8)
    assert wait_until(lambda: _peak_text(fresh) != before and "zone D" in _iso_text(fresh)), \
        (before, _peak_text(fresh), _iso_text(fresh))
    fresh.get_by_role("tab", name="plots").click()


def _open_setup(pg):
    button = pg.get_by_role("button", name="download setup (TOML)")
    if not button.is_visible():
        pg.get_by_text("save / load setup", exact=True).first.click()
    return button


def test_downloaded_setup_runs_with_maglev_simulate_and_reproduces_the_values(live, fresh, tmp_path):
    server, dash = live
    fresh.get_by_role("tab", name="controls").click()
    set_number(fresh, BEARING["kp"].label, 0.5)
    set_number(fresh, BEARING["unbalance_um"].label, 12.5)
    assert wait_until(lambda: dash.runs["bearing"].values["unbalance_um"] == 12.5 and dash.runs["bearing"].values["kp"] == 0.5)
    with fresh.expect_download(timeout=CEILING_MS) as info:
        _open_setup(fresh).click()
    path = tmp_path / info.value.suggested_filename
    info.value.save_as(path)
    text = path.read_text()
    assert 'base = "xu2017"' in text and "kp = 0.5" in text and "unbalance_um = 12.5" in text
    assert load_preset(path).values == dash.runs["bearing"].values
    out = subprocess.run([sys.executable, "-m", "maglev_core", "simulate", str(path), "--duration", "0.02", "--json"],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["preset"] == path.stem


def test_a_bad_uploaded_file_leaves_the_values_unchanged(live, fresh):
    server, dash = live
    _open_setup(fresh)
    before = dict(dash.runs["bearing"].values)
    fresh.locator("input[type=file]").first.set_input_files(
        {"name": "broken.toml", "mimeType": "text/plain", "buffer": b'base = "xu2017"\n[params]\nkp = 99\n'})
    fresh.get_by_text(re.compile("NOT LOADED")).first.wait_for(timeout=CEILING_MS)
    # the file is checked (and anything queued) before the message is written; two frames later
    # the sim thread has applied whatever was queued before it
    f = dash.sim.frames
    assert wait_until(lambda: dash.sim.frames >= f + 2)
    assert dash.runs["bearing"].values == before
    fresh.locator("input[type=file]").first.set_input_files(
        {"name": "good.toml", "mimeType": "text/plain", "buffer": b'base = "xu2017"\n[params]\nkp = 0.45\n'})
    assert wait_until(lambda: dash.runs["bearing"].sim is not None and dash.runs["bearing"].sim.values["kp"] == 0.45)


def _drawn_px(img: np.ndarray) -> int:
    """Pixels of the 3D view that are not its background (the corner pixel's colour)."""
    return int((np.abs(img - img[-1, 0]).sum(axis=2) > 60).sum())


SOFTWARE_GL_JS = """() => {
  const canvas = [...document.querySelectorAll('canvas')].filter(c => !c.closest('.uplot'))
    .sort((a, b) => b.width * b.height - a.width * a.height)[0];
  const gl = canvas.getContext('webgl2') || canvas.getContext('webgl');   // the context viser made
  const titles = [...document.querySelectorAll('.mantine-Notification-title')].map(e => e.textContent);
  const note = document.getElementById('maglev-software-gl');
  return {software: window.__maglevSoftwareGL ?? null, antialias: gl ? gl.getContextAttributes().antialias : null,
          notices: titles, note: note ? note.textContent : null,
          seen: window.__maglevNoticeSeen ?? null, closed: window.__maglevNoticeClosed ?? null};
}"""


def test_software_webgl_notice_gives_way_to_a_note_and_the_3d_view_has_no_msaa(page):
    """Headless Chromium here draws WebGL with SwiftShader: viser's "Software WebGL rendering
    detected" notice (it covers the top of the 3D view until closed) is closed after
    NOTICE_S, a one-line note stays, and the 3D view's context was made without MSAA
    (app/software_gl.py)."""
    from app.software_gl import NOTE, NOTICE_S

    assert wait_until(lambda: page.evaluate(SOFTWARE_GL_JS)["closed"] is not None)
    got = page.evaluate(SOFTWARE_GL_JS)
    assert got["software"] is True and got["antialias"] is False
    assert got["closed"] - got["seen"] >= 1000 * NOTICE_S - 50
    assert wait_until(lambda: not any("Software WebGL" in t for t in page.evaluate(SOFTWARE_GL_JS)["notices"]))
    assert page.evaluate(SOFTWARE_GL_JS)["note"] == NOTE
    box = page.locator("#maglev-software-gl").bounding_box()
    assert box is not None and box["y"] > VIEW["height"] / 2 and box["x"] + box["width"] <= VIEW["width"]


def test_the_table_is_drawn_from_its_own_closer_camera(live, fresh):
    """A switch to the table points the page's camera at it (from the bearing's camera it
    filled a quarter of the view); the bearing gets its camera back."""
    server, dash = live
    dash.sim.command("system", "table")
    fresh.get_by_text(re.compile(r"^table · t = .* · running")).first.wait_for(timeout=CEILING_MS)
    dash.sim.command("pause")
    try:
        client = next(iter(server.get_clients().values()))
        assert wait_until(lambda: np.allclose(client.camera.position, TABLE_CAMERA[0], atol=1e-3))
        own = settled_canvas(fresh)      # (the camera went out before the status line shown above)
        dash._point_camera(DEFAULT_CAMERA)     # the same table from the bearing's camera
        default = settled_canvas(fresh, differs_from=own)   # not two shots from before the move
        print(f"table drawn on {_drawn_px(own)} px from its camera, {_drawn_px(default)} px from the bearing's")
        assert _drawn_px(own) > 1.5 * _drawn_px(default)
    finally:
        dash.sim.command("run")
        dash.sim.command("system", "bearing")
    fresh.get_by_text(re.compile(r"^bearing · t = .* · running")).first.wait_for(timeout=CEILING_MS)
    assert np.allclose(server.initial_camera.position, DEFAULT_CAMERA[0])


def test_3d_view_pixels_change_with_coil_current_and_orbit(live, fresh):
    """At the default camera: a coil current or an orbit changes a measurable region."""
    server, dash = live
    dash.sim.stop()      # the last test of the module: nothing else writes the scene from here on
    assert wait_until(lambda: not dash.sim.is_alive())
    scene = dash.views["bearing"].scene

    shown = [0]

    def show(ix, orbit_um, previous=None):
        """Draw the pose; the canvas once it has settled on a picture other than ``previous``."""
        shown[0] += 1
        with server.atomic():     # the scene and a marker text arrive in the page together
            scene.update(BearingFrame(0.0, 0.0, ix, 0.0, 0.0, False))
            a = np.linspace(0, 2 * np.pi, 200)
            scene.orbit.update(orbit_um * np.cos(a), orbit_um * np.sin(a), scene.exaggeration)
            dash.status.content = f"pixel probe {shown[0]}"
        fresh.get_by_text(f"pixel probe {shown[0]}", exact=True).first.wait_for(state="attached", timeout=CEILING_MS)
        return settled_canvas(fresh, differs_from=previous)

    base = show(0.0, 0.0)
    hot = show(scene.current_full_scale_A, 0.0, base)
    moving = show(0.0, 10.0, hot)
    changed_coils, changed_orbit = changed_px(hot, base), changed_px(moving, base)
    print(f"3D pixels changed: coils at full current {changed_coils}, a 10 µm orbit {changed_orbit}")
    assert changed_coils > 100, changed_coils      # coil colours visible through the stator
    assert changed_orbit > 40, changed_orbit      # a 10 µm orbit inside the 150 µm circle
