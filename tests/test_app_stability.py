"""Dashboard stability panel (issue 5): badge, k_g root locus, RC speed bands and warning.

The GUI is driven from Python (no browser) as in test_app_unit.py; the sim thread is ticked by
hand, the analysis worker (thread + child process) runs for real. One dashboard is shared by
the module (the child imports python-control once); each test starts from the paper values.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np
import pytest

viser = pytest.importorskip("viser")

from polling import CEILING_S, wait_until  # noqa: E402
from servers import free_port  # noqa: E402

from app.dashboard import Dashboard  # noqa: E402
from app.stability_panel import ICON  # noqa: E402
from maglev_core.presets import load_preset  # noqa: E402


@pytest.fixture(scope="module")
def shared():
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    d = Dashboard(server, preset="xu2017", start=False)
    d.analysis.start()
    assert d.analysis.ready.wait(CEILING_S), "analysis process did not start"
    yield d
    d.stop()
    server.stop()


@pytest.fixture()
def dash(shared):
    d = shared
    if d.sim.active != "bearing":
        d.sim.command("system", "bearing")
    d.sim.command("paper_values")
    d.sim.command("run")
    settle(d)
    return d


def settle(d: Dashboard, timeout: float = CEILING_S) -> None:
    """Tick the sim (publishing) until the worker has analysed the newest values."""
    d.sim.tick(0.01)
    assert d.analysis.wait_idle(d.sim.active, timeout)
    d.sim.tick(0.01)


def panel(d: Dashboard):
    return d.views["bearing"].stability


def values(d: Dashboard) -> dict:
    return dict(d.runs["bearing"].values)


def test_slider_change_updates_the_badge(dash):
    """The badge follows a slider change (latency is measured by benchmarks/bench_stability_panel.py)."""
    view = dash.views["bearing"]
    before = panel(dash).badge.content
    assert "stable" in before and "ISO zone C" in before
    view.controls.handles["kp"].value = 0.55
    dash.sim.tick(0.01)                        # applies the request; the publish submits the values
    def badge_for_new_kp() -> bool:                # worker: submit -> badge result stored
        r = dash.analysis.snapshot("bearing")[0].get("badge")
        return r is not None and dict(r.values_key[1:]).get("kp") == 0.55

    assert wait_until(badge_for_new_kp, CEILING_S, 0.005), "no badge for the new kp"
    dash.sim.tick(0.01)                        # the next publish writes it
    from app.stability import bearing_badge    # the one verdict (issue 8)

    expected = bearing_badge(values(dash))
    assert expected["detail"] in panel(dash).badge.content
    assert panel(dash).badge.content != before


def test_unstable_kg_names_the_pole(dash):
    dash.views["bearing"].controls.handles["kg"].value = 3000.0
    settle(dash)
    text = panel(dash).badge.content
    assert "**unstable**" in text
    assert "pole at 76.2 Hz grows at 172 1/s" in text


def test_root_locus_marks_the_current_kg(dash):
    """The locus, its range and inside/outside are for the loop as simulated: with RC on at
    200 Hz that is the full loop (stable to k_g ≈ 1392), not PID + C_g's 914 (issue 8)."""
    from maglev_core.analysis.bearing import loops

    img_before = panel(dash).locus.image
    assert "k_g = 500 is inside" in panel(dash).locus_caption.content
    assert "0 < k_g < 1392.2" in panel(dash).locus_caption.content     # as `maglev analyze`'s sampled_with_rc
    assert "PID + C_g + RC" in panel(dash).locus_caption.content
    dash.views["bearing"].controls.handles["kg"].value = 1500.0
    settle(dash)
    cap = panel(dash).locus_caption.content
    assert "k_g = 1500 is **outside**" in cap
    assert "**unstable**" in panel(dash).badge.content                  # one verdict: badge and locus agree
    r = dash.analysis.snapshot("bearing")[0]["locus"].data
    full, _ = loops.split_dc_mode(loops.sampled_loop(values(dash), frozenset({"cg", "rc"})).poles(), True)
    ref = np.log(full) * values(dash)["sample_rate_hz"]
    assert r["current_kg"] == 1500.0
    got = np.array([complex(*p) for p in r["current_poles"]])
    slow = lambda p: np.sort_complex(p[p.real > -3000.0])     # the delay line's poles near z = 0 are ill-conditioned
    np.testing.assert_allclose(slow(got), slow(ref), rtol=1e-6, atol=1e-6)
    assert panel(dash).locus.image is not img_before
    assert panel(dash).locus.image.shape[2] == 3
    dash.views["bearing"].controls.handles["enable_rc"].value = False   # without RC: Fig. 4's loop
    settle(dash)
    cap = panel(dash).locus_caption.content
    assert "0 < k_g < 914.1" in cap and "k_g = 1500 is **outside**" in cap


def test_speed_into_unstable_band_warns_and_is_applied(dash):
    line = panel(dash).speed_line
    assert "65.2–400 Hz" in line.content and not panel(dash).warning_shown
    assert "65.2–400 Hz" in dash.views["bearing"].controls.handles["speed_hz"].hint
    dash.views["bearing"].controls.handles["speed_hz"].value = 40.0
    dash.sim.tick(0.01)
    dash.sim.tick(0.01)      # bands are cached per gains (not per speed): the warning is immediate
    assert panel(dash).warning_shown
    assert "unstable at 40 Hz" in line.content and "65.2–400 Hz" in line.content
    assert "Warning" in panel(dash).badge.content
    assert dash.runs["bearing"].sim.values["speed_hz"] == 40.0       # applied all the same
    settle(dash)
    assert "**unstable**" in panel(dash).badge.content and "38.5 Hz" in panel(dash).badge.content
    dash.views["bearing"].controls.handles["speed_hz"].value = 120.0
    dash.sim.tick(0.01)
    dash.sim.tick(0.01)
    assert not panel(dash).warning_shown


def test_simulation_keeps_running_while_the_analysis_works(dash):
    """A k_rc change recomputes the speed sweep (~0.7 s): the simulation keeps advancing meanwhile."""
    dash.views["bearing"].controls.handles["krc"].value = 1.1
    sim = dash.runs["bearing"].sim
    t_sim0 = sim.t_s
    frames0 = dash.sim.frames
    durations = []
    busy_seen = False
    dash.sim.tick(0.02)

    def frame_then_idle() -> bool:          # a frame every ~20 ms until the analysis is idle
        nonlocal busy_seen
        t = time.monotonic()
        dash.sim.tick(0.02)
        durations.append(time.monotonic() - t)
        busy_seen |= dash.analysis.snapshot("bearing")[1]
        return dash.analysis.wait_idle("bearing", 0.0) and len(durations) > 10

    assert wait_until(frame_then_idle, CEILING_S, 0.02), "the analysis never became idle"
    assert busy_seen
    assert dash.analysis.wait_idle("bearing", 0.0)
    assert sim.t_s - t_sim0 == pytest.approx(0.02 * (len(durations) + 1), rel=0.05)
    assert dash.sim.frames - frames0 == len(durations) + 1
    # the analysis runs in another process, so it never holds this process's GIL; how long a
    # tick takes meanwhile is measured by benchmarks/bench_stability_panel.py, not asserted here
    assert dash.analysis._proc is not None and dash.analysis._proc.pid != os.getpid()


def test_table_badge_per_axis(dash):
    if "table" not in dash.runs:
        pytest.skip("table model not available")
    dash.controls.system.value = "table"
    settle(dash)
    view = dash.views["table"]
    text = view.stability.badge.content
    for axis in ("heave z", "roll b·α", "pitch a·β"):
        assert axis in text
    assert text.count("**stable**") == 3 and "3.2 Hz" in text
    view.controls.handles["kp_z"].value = 12.0           # above the sampled K_p limit of heave (10.4)
    settle(dash)
    text = view.stability.badge.content
    assert "heave z: " + ICON["unstable"] + " **unstable**" in text and text.count("**stable**") == 2
    dash.sim.command("paper_values")
    dash.controls.system.value = "bearing"
    settle(dash)


def test_startup_does_not_import_python_control():
    code = ("import sys, viser, socket\n"
            "from app.dashboard import Dashboard\n"
            "s = socket.socket(); s.bind(('127.0.0.1', 0)); port = s.getsockname()[1]; s.close()\n"
            "server = viser.ViserServer(host='127.0.0.1', port=port, verbose=False)\n"
            "d = Dashboard(server, start=False)\n"
            "d.sim.tick(0.01)\n"
            "print('control' in sys.modules, 'maglev_core.analysis' in sys.modules)\n"
            "print(d.views['bearing'].stability.badge.content)\n"
            "d.stop(); server.stop()\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                         cwd=os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    assert out.returncode == 0, out.stderr
    lines = [x for x in out.stdout.splitlines() if x.strip() and not x.startswith(("╭", "│", "╰", "(viser)"))]
    assert lines[0] == "False False"
    assert "analysing" in out.stdout


def test_preset_values_are_the_ones_analysed(dash):
    """The hook fires after a reset/preset load too (values from the preset file)."""
    dash.sim.command("preset", "xu2017")
    settle(dash)
    r = dash.analysis.snapshot("bearing")[0]["badge"]
    assert dict(r.values_key[1:])["kg"] == load_preset("xu2017").values["kg"]


@pytest.mark.browser
def test_badge_is_visible_in_a_real_browser():
    from browsers import CEILING_MS, chromium, open_page   # skips this test without Chromium

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    d = Dashboard(server, preset="xu2017", start=True)
    try:
        with chromium() as browser:
            page = open_page(browser, server, {"width": 1400, "height": 900}, until="Maglev Lab")
            badge = page.get_by_text("slowest mode 3.3 Hz decays at 31.8 1/s").first   # the one verdict (issue 8)
            badge.wait_for(state="visible", timeout=CEILING_MS)  # child start-up: python-control import
            bands = page.get_by_text("65.2–400 Hz").first   # the slow lane answers after the badge
            bands.wait_for(state="visible", timeout=CEILING_MS)
    finally:
        d.stop()
        server.stop()
