"""Issue 27, "export what you see": the timeline's "download the 3D motion (HTML)" button in a
real browser gives one HTML file that, opened from a ``file://`` URL in a page that may reach no
server at all (every http/ws request is aborted and recorded), plays the bearing's recorded
motion: two screenshots of its 3D view differ, while the same file with the motion frames
stripped (the scene alone) shows no change between two screenshots."""

from __future__ import annotations

import re

import numpy as np
import pytest
from browsers import CEILING_MS, canvas_png, open_page, wait_until   # skips the module without Chromium

from app import motion_export


def _played(browser, path) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Open ``path`` with every non-file request refused; two 3D-view screenshots 0.8 s apart."""
    ctx = browser.new_context(viewport={"width": 1000, "height": 700})
    asked: list[str] = []

    def refuse(route):
        asked.append(route.request.url)
        route.abort()
    ctx.route("http://**/*", refuse)
    ctx.route("https://**/*", refuse)
    ctx.route("ws://**/*", refuse)      # (websockets are not routed by Playwright; none is opened: see below)
    pg = ctx.new_page()
    sockets: list[str] = []
    pg.on("websocket", lambda ws: sockets.append(ws.url))
    try:
        pg.set_default_timeout(CEILING_MS)
        pg.goto(path.as_uri())
        pg.locator("canvas").first.wait_for()
        # viser's player: its bar's hidden input holds the playback time (s) once the file is loaded
        now = "() => { const i = document.querySelector('input[type=hidden]'); return i ? parseFloat(i.value) : NaN; }"
        assert wait_until(lambda: pg.evaluate(now) > 0.1), "the player never started"
        # and its 3D view shows the machine (not the blank canvas of the first frames)
        assert wait_until(lambda: int((np.abs(canvas_png(pg) - 255).sum(axis=2) > 60).sum()) > 5000), "nothing drawn"
        t0, a = pg.evaluate(now), canvas_png(pg)
        # 0.8 s of playback later (by the player's clock, not the wall's)
        assert wait_until(lambda: abs(pg.evaluate(now) - t0) >= 0.8), (t0, pg.evaluate(now))
        b = canvas_png(pg)
        return a, b, asked + sockets
    finally:
        ctx.close()


def test_the_downloaded_3d_motion_plays_from_a_file_with_no_server(live, browser, tmp_path):
    server, dash = live
    run = dash.runs["bearing"]
    assert wait_until(lambda: run.timeline is not None and run.timeline.span() is not None
                      and run.timeline.span()[1] - run.timeline.span()[0] > 2.0)
    pg = open_page(browser, server)
    try:
        pg.get_by_text("timeline (this tab)").first.click()
        with pg.expect_download(timeout=CEILING_MS) as dl:
            pg.get_by_role("button", name="download the 3D motion (HTML)").click()
        path = tmp_path / dl.value.suggested_filename
        dl.value.save_as(path)
    finally:
        pg.close()
    assert path.name.startswith("bearing_motion_t") and path.suffix == ".html"
    size = path.stat().st_size
    assert 0.5e6 < size < 3e6, size                      # viser's page (0.82 MB) + a few seconds of motion
    a, b, asked = _played(browser, path)
    assert asked == [], asked                            # it asked no server for anything
    moved = np.abs(a - b).sum(axis=2) > 30
    assert moved.sum() > 50, moved.sum()                 # the rotor moved between the two screenshots


def test_the_recording_is_the_frames_drawn_by_the_bearing_scene(live, tmp_path, browser):
    """The file without motion (one frame repeated) is still: what moves is the recorded motion."""
    server, dash = live
    run = dash.runs["bearing"]
    assert wait_until(lambda: run.timeline is not None and run.timeline.span() is not None)
    t_end = run.timeline.span()[1]
    motion = motion_export.frames(run.timeline, t_end, float(run.values["speed_hz"]),
                                  dash.views["bearing"].scene.g.spin_slowdown, span_s=2.0)
    assert len(motion) == pytest.approx(2.0 * motion_export.FPS + 1, abs=1)
    t = np.array([f["t_s"] for f in motion])
    assert np.all(np.diff(t) > 0) and t[-1] == pytest.approx(t_end, abs=2 / motion_export.FPS)
    still = [dict(motion[0])] * len(motion)
    page = motion_export.standalone_html(motion_export.recording(dict(run.values), still), "still <b>")
    assert b"<title>still &lt;b&gt;</title>" in page      # the title is text, never markup
    path = tmp_path / "still.html"
    path.write_bytes(page)
    a, b, asked = _played(browser, path)
    assert asked == []
    assert (np.abs(a - b).sum(axis=2) > 30).sum() <= 50


def test_the_charts_of_the_moment_download_as_a_png_of_what_the_tab_shows(live, browser, tmp_path):
    """Paused at a moment, "download these charts (PNG)" gives a PNG of the two charts the tab
    shows: both panels drawn (their traces' colours present), the moment in the file's name."""
    from PIL import Image

    server, dash = live
    pg = open_page(browser, server)
    try:
        pg.get_by_text("timeline (this tab)").first.click()
        pg.get_by_role("button", name="pause here (look back)").click()
        pg.get_by_text("this tab shows t =").first.wait_for()
        with pg.expect_download(timeout=CEILING_MS) as dl:
            pg.get_by_role("button", name="download these charts (PNG)").click()
        path = tmp_path / dl.value.suggested_filename
        dl.value.save_as(path)
        shown = pg.get_by_text("this tab shows t =").first.text_content()
    finally:
        pg.close()
    assert path.name.startswith("bearing_charts_t") and path.suffix == ".png"
    t_file = float(path.stem.split("_t")[1][:-1])
    t_shown = float(re.search(r"this tab shows t = ([0-9.]+) s", shown).group(1))
    assert abs(t_file - t_shown) <= 5e-4, (path.name, shown)             # the moment the tab showed
    img = np.asarray(Image.open(path).convert("RGB")).astype(int)
    h = img.shape[0]

    def has(colour: str, part: np.ndarray) -> bool:
        rgb = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)])
        return int((np.abs(part - rgb).sum(axis=2) < 40).sum()) > 100
    top, bottom = img[: h // 2], img[h // 2:]
    for part in (top, bottom):                       # i_x / x blue and i_y / y orange in both charts
        assert has("#1971c2", part) and has("#e8590c", part)
