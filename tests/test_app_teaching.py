"""Dashboard features for teaching (issue 11), driven from Python with the sim thread ticked
by hand: preset list per machine, "building…", compare runs, held spectrum scale, save/load
setup, presentation mode."""

from __future__ import annotations


import pytest

viser = pytest.importorskip("viser")

from polling import CEILING_S  # noqa: E402
from servers import unstarted_dashboard  # noqa: E402

from app.dashboard import Dashboard  # noqa: E402
from app.plots import BIG_FONT_PX  # noqa: E402
from app.preset_catalog import system_of  # noqa: E402
from app.sim_thread import Happened  # noqa: E402
from maglev_core.presets import load_preset  # noqa: E402


@pytest.fixture(scope="module")
def dash():
    with unstarted_dashboard() as d:
        yield d


@pytest.fixture()
def bearing(dash):
    dash.sim.command("system", "bearing")
    dash.sim.command("paper_values")
    run_for(dash, 0.1)
    return dash


def run_for(d: Dashboard, seconds: float, tick: float = 0.05) -> None:
    for _ in range(int(round(seconds / tick))):
        d.sim.tick(tick)


def test_preset_list_is_the_active_machines(dash):
    # the bearing's presets: xu2017*, but not xu2017-rotor (the whole rotor is its own machine)
    assert set(dash.controls.preset.options) == {n for n in dash.presets.labels if n.startswith("xu2017")
                                                 and system_of(n) == "bearing"}
    assert "xu2017-rotor" in dash.presets.labels and "xu2017-rotor" not in dash.controls.preset.options
    if "table" not in dash.runs:
        pytest.skip("no table model")
    seen = []
    real = dash.changed

    def changed(event, state):
        if event.what is Happened.BUILDING:
            seen.append(event.run.sim is None)
        real(event, state)

    dash.changed = changed          # the sim thread tells its page (the dashboard) what happened
    try:
        dash.controls.system.value = "table"
        dash.sim.tick(0.05)
    finally:
        del dash.changed
    assert seen in ([True], [])            # "building…" went out before the simulator existed
    assert set(dash.controls.preset.options) == {n for n in dash.presets.labels if n.startswith("hu2009")}
    assert dash.controls.preset.value == "hu2009" and dash.sim.active == "table"
    dash.controls.system.value = "bearing"
    dash.sim.tick(0.05)
    assert dash.controls.preset.value == "xu2017"


def test_reference_stays_after_a_gain_change_and_clears(bearing):
    dash = bearing
    view = dash.views["bearing"]
    for _ in range(40):                 # the live figures are written every few frames
        if "Last 50 ms" in view.figures.content:
            break
        dash.sim.tick(0.05)
    dash.sim.command("hold")
    run_for(dash, 0.1)
    plot = view.time_plots[0]
    assert plot.reference is not None and len(plot.handle.series) == 1 + 2 * len(plot.series)
    held = [r.copy() for r in plot.reference[1]]
    assert dash.reference.text.visible and "Reference" in dash.reference.text.content
    # the held table's header says it is the reference (held and live both read "Last 50 ms")
    held_text = dash.reference.text.content
    assert held_text.startswith("**Reference (held at t = ") and "s): last 50 ms**" in held_text, held_text
    assert "Last 50 ms" not in held_text and "Last 50 ms" in view.figures.content
    dash.sim.set_param("bearing", "kp", 0.6)
    run_for(dash, 0.2)
    assert all((a == b).all() for a, b in zip(held, plot.reference[1]))        # unchanged ghost
    assert len(plot.handle.data) == 1 + 2 * len(plot.series)                   # live + ghost sent
    assert view.spectrum.reference is not None
    dash.sim.command("clear_reference")
    dash.sim.tick(0.05)
    assert plot.reference is None and len(plot.handle.series) == 1 + len(plot.series)
    assert not dash.reference.text.visible


def test_spectrum_scale_is_held_when_the_lines_shrink(bearing):
    dash = bearing
    dash.sim.set_param("bearing", "enable_rc", False)
    dash.sim.command("reset")
    run_for(dash, 0.4)
    spectrum = dash.views["bearing"].spectrum
    top = spectrum.top
    assert top > 10 * spectrum.floor
    dash.sim.set_param("bearing", "enable_rc", True)
    run_for(dash, 0.6)
    assert spectrum.top == top                    # the axis did not follow the lines down


def test_download_setup_has_base_and_only_changed_values(bearing, tmp_path):
    dash = bearing
    dash.sim.set_param("bearing", "kp", 0.55)
    dash.sim.set_param("bearing", "speed_hz", 150.0)
    dash.sim.tick(0.05)
    dash.sim.command("download_setup", None)
    dash.sim.tick(0.05)
    name, content = dash.last_setup
    text = content.decode()
    assert 'base = "xu2017"' in text and "kp = 0.55" in text and "speed_hz = 150.0" in text
    path = tmp_path / name
    path.write_bytes(content)
    assert load_preset(path).values == dash.runs["bearing"].values


def test_uploaded_setup_loads_and_a_bad_one_changes_nothing(bearing):
    dash = bearing
    good = b'base = "xu2017"\n[params]\nunbalance_um = 12.5\nkp = 0.5\n'
    dash.setup.received("mine.toml", good)
    run_for(dash, 0.1)
    assert dash.runs["bearing"].values["unbalance_um"] == 12.5 and dash.runs["bearing"].sim.values["kp"] == 0.5
    assert "LOADED" in dash.setup.message.content
    before = dict(dash.runs["bearing"].values)
    for bad in (b'base = "xu2017"\n[params]\nkp = 99\n', b"not toml at all [[[", b'base = "nosuch"\n',
                b'base = "xu2017"\n[params]\nwarp = 1\n', b"\xff\xfe\x00"):
        dash.setup.received("bad.toml", bad)
        run_for(dash, 0.1)
        assert "NOT LOADED" in dash.setup.message.content and "nothing was changed" in dash.setup.message.content
        assert dash.runs["bearing"].values == before


def test_csv_export_starts_with_the_setup(bearing):
    dash = bearing
    dash.sim.command("export", None)
    dash.sim.tick(0.05)
    assert dash.exporter.wait_idle(CEILING_S)          # formatted on its own thread (app/export.py)
    text = dash.last_export[1].decode()
    assert text.startswith("# Maglev Lab ") and "preset xu2017" in text.splitlines()[0]
    assert "# kp = " in text


def test_presentation_mode_enlarges_the_charts(bearing):
    dash = bearing
    plot = dash.views["bearing"].time_plots[0]
    dash.sim.command("present", True)
    dash.sim.tick(0.05)
    assert all(a.get("font", "").startswith(f"{BIG_FONT_PX}px") for a in plot.handle.axes)
    assert "font-size" in dash.presentation.style.content
    figures = dash.views["bearing"].figures
    assert figures.order > max(p.handle.order for p in dash.views["bearing"].time_plots)   # below the charts
    dash.sim.command("present", False)
    dash.sim.tick(0.05)
    assert "font-size" not in dash.presentation.style.content and "font" not in plot.handle.axes[0]
    assert "--mantine-color-dimmed" in dash.presentation.style.content   # the AA label colours stay


def test_loaded_chip_shows_only_while_the_loaded_values_run(bearing):
    """Issue 22 point 10: the "LOADED …" chip went on saying so after "reset to paper values"
    and on another machine. It shows while the loaded values run (a reset keeps them), not on
    another machine (and again when back), and is gone once the values are the paper's."""
    dash = bearing
    dash.setup.received("setup_saved.toml", b'base = "xu2017"\n[params]\nunbalance_um = 12.5\n')
    run_for(dash, 0.1)
    assert dash.setup.message.visible and "LOADED" in dash.setup.message.content
    dash.sim.command("reset")
    run_for(dash, 0.1)
    assert dash.setup.message.visible
    if "table" in dash.runs:
        dash.sim.command("system", "table")
        run_for(dash, 0.3)
        assert not dash.setup.message.visible
        dash.sim.command("system", "bearing")
        run_for(dash, 0.3)
        assert dash.setup.message.visible
    dash.sim.command("paper_values")
    run_for(dash, 0.1)
    assert not dash.setup.message.visible
    dash.setup.received("bad.toml", b"not toml at all [[[")
    assert dash.setup.message.visible and "NOT LOADED" in dash.setup.message.content
    dash.sim.command("preset", "xu2017-pid-only")
    run_for(dash, 0.1)
    assert not dash.setup.message.visible            # a refusal is about the last try, not for good
