"""Fast dashboard tests: the GUI driven from Python (no browser), the sim thread ticked by hand."""

from __future__ import annotations

import html

import math
import socket
import urllib.request

import numpy as np
import pytest

viser = pytest.importorskip("viser")

from polling import CEILING_S  # noqa: E402

from app import plots  # noqa: E402
from app.dashboard import Dashboard  # noqa: E402
from app.panels import SCENARIO_ONLY  # noqa: E402
from app.request_queue import Kind  # noqa: E402
from maglev_core.bearing.params import SPACE as BEARING  # noqa: E402


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture()
def dash():
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    d = Dashboard(server, preset="xu2017", start=False)
    yield d
    d.stop()
    server.stop()


def run_for(d: Dashboard, seconds: float, tick: float = 0.05) -> None:
    for _ in range(int(round(seconds / tick))):
        d.sim.tick(tick)


def current_plot(d: Dashboard):
    return d.views["bearing"].time_plots[0]


def test_controls_are_derived_from_the_parameter_space(dash):
    handles = dash.views["bearing"].controls.handles
    assert set(handles) == {p.name for p in BEARING} - SCENARIO_ONLY
    for p in BEARING:
        if p.name in SCENARIO_ONLY:
            continue
        h = handles[p.name]
        assert h.label == p.label
        assert p.help.split("(")[0].strip() in h.hint
        if p.unit:
            assert p.unit in h.hint
        if p.kind == "float" and hasattr(h, "min"):
            assert (h.min, h.max) == (p.low, p.high)
    for name in ("kp", "ki", "kd", "kg", "krc", "speed_hz", "unbalance_um"):
        # typed numbers, parsed on the server (app/number_input.py): exactly what was typed
        assert type(handles[name]).__name__ == "GuiTextHandle"
        assert float(handles[name].value) == dash.runs["bearing"].values[name]
    assert type(handles["enable_cg"]).__name__ == "GuiCheckboxHandle"


def test_slider_change_reaches_the_simulation_without_reset(dash):
    run_for(dash, 0.2)
    t_before = dash.runs["bearing"].sim.t_s
    disp = dash.views["bearing"].time_plots[1]
    pp_before = np.ptp(disp.handle.data[1])
    dash.views["bearing"].controls.handles["unbalance_um"].value = 40.0
    run_for(dash, 0.2)
    sim = dash.runs["bearing"].sim
    assert sim.values["unbalance_um"] == 40.0
    assert sim.t_s > t_before + 0.15          # state continued: no reset
    assert np.ptp(disp.handle.data[1]) > 3 * pp_before


def test_low_power_parts_lower_the_plotted_current(dash):
    h = dash.views["bearing"].controls.handles
    h["enable_cg"].value = False
    h["enable_rc"].value = False
    dash.sim.command("reset")
    run_for(dash, 0.3)
    i_pid = np.abs(current_plot(dash).handle.data[1]).mean()
    h["enable_cg"].value = True
    h["enable_rc"].value = True
    run_for(dash, 0.6)
    i_low = np.abs(current_plot(dash).handle.data[1]).mean()
    assert i_pid > 0.2            # the DC current carrying gravity (≈ 0.25 A)
    assert i_low < 0.2 * i_pid


def test_non_live_parameter_waits_for_reset(dash):
    h = dash.views["bearing"].controls.handles["sample_rate_hz"]
    h.value = 10000.0
    run_for(dash, 0.1)
    run = dash.runs["bearing"]
    assert "sample_rate_hz" in run.pending_reset
    dash.sim.command("reset")
    run_for(dash, 0.05)
    assert math.isclose(run.sim.dt_s, 1e-4)
    assert not run.pending_reset


def test_reset_to_paper_values_restores_the_preset(dash):
    h = dash.views["bearing"].controls.handles["kp"]
    h.value = 1.0
    run_for(dash, 0.05)
    dash.sim.command("paper_values")
    run_for(dash, 0.05)
    assert float(h.value) == pytest.approx(0.4)
    assert dash.runs["bearing"].sim.values["kp"] == pytest.approx(0.4)


def test_unstable_gain_touches_down_bounded_and_says_so(dash):
    # without the lift-off logic the rotor stays down (with it, it lifts off and touches down
    # again in turn: tests/test_bearing_recovery.py)
    dash.views["bearing"].controls.handles["liftoff_logic"].value = False
    dash.views["bearing"].controls.handles["kg"].value = 3000.0
    run_for(dash, 1.2)
    sim = dash.runs["bearing"].sim
    assert sim.status()["touchdown"]
    assert all(np.all(np.isfinite(v)) for v in dash.runs["bearing"].buffer.latest().values())
    assert "Touchdown" in dash.status.content
    assert dash.views["bearing"].scene._last_contact is True     # backup bearings drawn red
    dash.sim.command("paper_values")
    run_for(dash, 0.3)
    assert not dash.runs["bearing"].sim.status()["touchdown"]


def test_exception_in_sim_is_shown_and_server_keeps_serving(dash):
    run = dash.runs["bearing"]

    def boom(n):
        raise RuntimeError("kernel exploded (test)")

    run.sim.advance = boom
    dash.sim.tick(0.05)
    assert dash.error.visible and "kernel exploded (test)" in html.unescape(dash.error.content)   # shown as text
    assert dash.sim.error and not dash.sim.running
    port = dash.server.get_port()
    assert urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=CEILING_S).status == 200
    dash.sim.command("reset")           # a fresh simulator; the run can start again
    dash.sim.command("run")
    run_for(dash, 0.1)
    assert not dash.error.visible and dash.sim.error is None


def test_csv_export_of_recorded_traces(dash):
    run_for(dash, 0.1)
    dash.sim.command("export", None)
    dash.sim.tick(0.0)
    assert dash.exporter.wait_idle(CEILING_S)       # formatted off the sim thread (app/export.py)
    name, content = dash.last_export
    lines = [ln for ln in content.decode().splitlines() if not ln.startswith("#")]   # setup header
    assert name.startswith("bearing_traces") and name.endswith(".csv")
    assert lines[0].split(",")[:3] == ["t_s", "x_um", "y_um"]
    assert len(lines) - 1 == len(dash.runs["bearing"].buffer)
    t = np.array([float(r.split(",")[0]) for r in lines[1:]])
    assert np.allclose(np.diff(t), 5e-5, rtol=1e-3)


def test_speed_and_pause(dash):
    dash.sim.command("speed", 0.1)
    run_for(dash, 1.0)
    assert dash.runs["bearing"].sim.t_s == pytest.approx(0.1, abs=0.01)
    dash.sim.command("pause")
    t = dash.runs["bearing"].sim.t_s
    run_for(dash, 0.2)
    assert dash.runs["bearing"].sim.t_s == t


def test_scene_meshes_and_coil_colours(dash):
    scene = dash.views["bearing"].scene
    names = " ".join(scene.mesh_names)
    for part in ("stator", "pm_ring", "poles", "coil_+X", "sensor_x", "backup_bearing", "rotor/shaft", "rotor/wheel"):
        assert part in names
    dash.views["bearing"].controls.handles["enable_cg"].value = False
    dash.views["bearing"].controls.handles["enable_rc"].value = False
    dash.sim.command("reset")
    run_for(dash, 0.1)
    coil = scene.coils[0][0]
    assert coil.color != (184, 134, 80)         # 0.25 A DC: not the idle copper colour


def test_envelope_keeps_extremes_without_aliasing():
    dt = 5e-5
    t = np.arange(0, 0.2, dt)
    y = np.sin(2 * np.pi * 200 * t)
    tx, (e,) = plots.envelope(t, [y], buckets=300)
    assert len(tx) == 600 and np.all(np.diff(tx) > 0)
    assert e.max() == pytest.approx(1.0, abs=1e-3) and e.min() == pytest.approx(-1.0, abs=1e-3)
    # naive decimation to the same point count would alias the 200 Hz wave
    f, a = plots.amplitude_spectrum(y[-2000:], dt)
    assert f[np.argmax(a)] == pytest.approx(200.0)
    assert a.max() == pytest.approx(1.0, rel=0.02)


def test_switch_to_the_table_step_and_push(dash):
    if "table" not in dash.runs:
        pytest.skip("table model not available")
    run_for(dash, 0.1)
    t_bearing = dash.runs["bearing"].sim.t_s
    dash.controls.system.value = "table"           # as the dropdown in the page does
    run_for(dash, 0.3)
    assert dash.sim.active == "table"
    assert dash.runs["bearing"].sim.t_s == pytest.approx(t_bearing)   # the other machine pauses
    assert not dash.views["bearing"].scene.frame.visible and dash.views["table"].scene.frame.visible
    view = dash.views["table"]
    z0 = dash.runs["table"].buffer.latest(1)["z_um"][-1]
    view.buttons[0].value = True       # viser's button handle: assigning a value "clicks" it
    run_for(dash, 0.6)
    z1 = dash.runs["table"].buffer.latest(1)["z_um"][-1]
    assert abs(z1 - z0) > 300          # lifted by ≈ step_mm
    assert "overshoot" in view.figures.content
    view.buttons[1].value = True
    dash.sim.tick(0.02)
    assert view.scene.push_arrow.visible
    run_for(dash, 0.5)
    assert "push: peak" in view.figures.content
    dash.controls.system.value = "bearing"
    run_for(dash, 0.05)
    assert dash.sim.active == "bearing" and dash.views["bearing"].scene.frame.visible


def test_3d_orbit_detail_magnifies_the_orbit_around_its_centre_and_states_its_factor():
    """The 3D inset's detail (app/orbit_inset.py): a 10 µm orbit at the 60 µm offset, a few
    pixels at the clearance circle's scale, is drawn ≥ 10× larger around its centre, inside
    the detail's square, and the label states the factor and the centre; a touchdown-size
    orbit shows the whole clearance (red)."""
    import viser

    from app.orbit_inset import OrbitInset

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        inset = OrbitInset(server, "/t", 150.0, detail=True)
        d = inset.detail
        t = np.arange(0, 0.05, 5e-5)
        x, y = 60.0 + 5.0 * np.cos(2 * np.pi * 200 * t), 60.0 + 5.0 * np.sin(2 * np.pi * 200 * t)
        inset.update(x, y, 10.0)
        assert d.scale_m_per_um >= 10 * inset.scale_m_per_um
        assert d.zoom.center_um == (60.0, 60.0)
        assert f"×{d.scale_m_per_um * 1e6:,.0f}" in d.label.text and "x 60, y 60 µm" in d.label.text
        p = d.trail.points.reshape(-1, 3) - d.centre
        u, v = p @ inset.right, p @ inset.up
        assert np.ptp(u) > 0.5 * d.radius_m                        # the orbit spans the detail
        assert np.all(np.abs(u) <= d.radius_m + 1e-9) and np.all(np.abs(v) <= d.radius_m + 1e-9)
        assert not d.clearance.visible
        inset.update(400.0 * np.cos(2 * np.pi * 200 * t), 400.0 * np.sin(2 * np.pi * 200 * t), 10.0)
        assert d.zoom.limit_um == pytest.approx(180.0) and d.clearance.visible
        assert "whole clearance" in d.label.text
    finally:
        server.stop()


def test_a_published_frame_sends_only_what_changed(dash):
    """Per frame: the rotor pose, the plots' data and (every few frames) figures, orbit,
    status -- no mesh re-upload, no coil colour unless its colour step changes."""
    import viser.infra._async_message_buffer as amb

    run_for(dash, 0.3)
    sent: list[str] = []
    orig = amb.AsyncMessageBuffer.push

    def push(buf, m):
        sent.append(type(m).__name__)
        return orig(buf, m)

    amb.AsyncMessageBuffer.push = push
    try:
        run_for(dash, 0.6, tick=1 / 30)
    finally:
        amb.AsyncMessageBuffer.push = orig
    frames = 18
    assert not any("Mesh" in n for n in sent)                    # poses only, never geometry
    assert sent.count("SceneNodeUpdateMessage") <= 2 * frames    # colours: only on a colour step
    assert len(sent) / frames < 10
    gui_updates = sent.count("GuiUpdateMessage") / frames
    assert gui_updates < 6                                       # 3 time plots + spectrum + a few


def test_time_plots_are_decimated_to_the_chart_width_with_envelopes(dash):
    run_for(dash, 0.3)
    data = current_plot(dash).handle.data
    assert len(data[0]) == 2 * plots.BUCKETS <= 300              # ≈ one point per pixel column
    ix = dash.runs["bearing"].buffer.latest(int(round(0.05 / dash.runs["bearing"].sim.dt_s)))["ix_A"]
    # every sample of the window is in a bucket, the oldest ones too
    assert data[1].max() == pytest.approx(ix.max()) and data[1].min() == pytest.approx(ix.min())


@pytest.mark.parametrize("window_s", [0.05, 0.2, 1.0, 2.0])
@pytest.mark.parametrize("dt", [5e-5, 1e-4])
def test_envelope_spans_the_whole_window(window_s, dt):
    """The oldest samples are plotted too (the old decimation dropped up to 139 of them: a
    0.05 s window began at -0.042 s), and each bucket keeps its extremes."""
    n = int(round(window_s / dt))                       # as app/view_base.py cuts the window
    t = np.arange(n) * dt
    t = t - t[-1]
    y = np.zeros(n)
    y[0], y[-1], y[n // 2] = -3.0, 2.0, 5.0             # extremes at the oldest, newest, middle sample
    tx, (e,) = plots.envelope(t, [y])
    bin_s = window_s / plots.BUCKETS
    assert len(tx) == 2 * plots.BUCKETS and np.all(np.diff(tx) >= 0)
    assert -window_s <= tx[0] <= -window_s + bin_s
    assert tx[-1] >= -bin_s
    assert e[:2].min() == -3.0 and e.max() == 5.0 and e[-2:].max() == 2.0


@pytest.mark.parametrize("window_s", [0.05, 0.2])
def test_time_plot_starts_at_the_left_edge_of_the_window(dash, window_s):
    dash.sim.command(Kind.WINDOW, window_s)
    run_for(dash, window_s + 0.1)
    assert dash.settings["bearing"].window_s == window_s
    tx = current_plot(dash).handle.data[0]
    assert len(tx) == 2 * plots.BUCKETS
    assert tx[0] <= -window_s + window_s / plots.BUCKETS


def test_spectrum_axis_ticks_only_decades_with_every_label_inside_the_chart(dash):
    """The log axis: a tick at each decade (uPlot's own drew 1…9 of every decade) and each
    decade labelled, the top one below the chart's top edge (it was cut in half there)."""
    sp = dash.views["bearing"].spectrum
    run_for(dash, 0.3)
    assert sp.top >= 100 * sp.floor                       # the 200/400/600 Hz lines grew the held scale
    for big in (False, True):
        sp.style(big)
        y = sp.handle.axes[1]
        assert y["splits"] == tuple(10.0 ** k for k in range(round(math.log10(sp.floor)), round(math.log10(sp.top)) + 1))
        assert y["values"][0] == "0.001" and y["values"][-1] == plots.decade_label(sp.top) and "" not in y["values"]
        assert y.get("font", "").startswith("16px") == big
        lo, hi = sp.handle.scales["y"]["range"]
        assert lo < sp.floor and hi > sp.top * 1.5       # room for half a label above the top tick
    assert plots.decade_label(1000.0) == "1,000" and plots.decade_label(0.01) == "0.01"
    many = plots.decade_axis(1e-3, 1e5)                   # 9 decades: every 2nd labelled, the top one too
    assert many["values"][-1] == "1e5" and many["values"][1] == "" and sum(v != "" for v in many["values"]) == 5


def _tick_room_px(y_range, ticks, plot_px: float) -> float:
    """Pixels between the chart's top (bottom) edge and its top (bottom) tick."""
    lo, hi = y_range
    return min(hi - ticks[-1], ticks[0] - lo) / (hi - lo) * plot_px


@pytest.mark.parametrize("lo, hi, min_span", [(-0.05, 0.02, 0.01), (-0.0151, 0.0149, 0.01), (-500.000002, -499.999999, 0.1),
                                              (31.72, 31.91, 0.1), (55.3, 64.8, 0.1), (-12.0, 1530.0, 0.1),
                                              (-0.004, 0.013, 0.01), (1e-12, 3e-12, 0.01)])
def test_time_plot_end_ticks_lie_inside_the_chart_in_both_modes(lo, hi, min_span):
    """The y axis' ticks are ours (uPlot chose 2.5-steps by pixel space: "0.025" sat 2 px under
    the top of the presentation chart, cut): the data inside, the end ticks on the rounded ends,
    ≥ half a 16 px label from each edge of the flat presentation chart, ≤ 5 ticks that do not touch."""
    from app.presentation import NORMAL_ASPECT, NORMAL_WIDTH_PX, PRESENT_ASPECT, PRESENT_WIDTH_PX

    y_range, ticks = plots.span_ticks(lo, hi, min_span)
    assert y_range[0] < ticks[0] <= lo and hi <= ticks[-1] < y_range[1]
    assert ticks[-1] - ticks[0] >= min_span * (1 - 1e-9) and 2 <= len(ticks) <= 5
    step = ticks[1] - ticks[0]
    assert plots.nice_step(step) == pytest.approx(step) and np.allclose(np.diff(ticks), step)
    for width, aspect in ((PRESENT_WIDTH_PX, PRESENT_ASPECT), (NORMAL_WIDTH_PX, NORMAL_ASPECT)):
        plot_px = (width - 140) / aspect         # the plotting area: the panel less its margins and the y axis
        assert _tick_room_px(y_range, ticks, plot_px) >= plots.BIG_FONT_PX / 2
        assert step / (y_range[1] - y_range[0]) * plot_px >= plots.BIG_FONT_PX + 2   # labels do not touch
    labels = [plots.tick_label(v, step) for v in ticks]
    assert len(set(labels)) == len(labels) and not any(s.startswith("-") for s in labels)


def test_time_plot_min_span_is_its_units_resolution_and_a_resting_signal_reads_flat(dash):
    """A near-constant signal is not auto-scaled to its noise: the table at rest read
    "−499.995 … −500.01 µm" (5 nm ticks); the smallest span is SPAN_RESOLUTIONS resolutions
    of the unit (app/numbers.py), so it reads −500 with ticks ≥ 0.05 µm apart."""
    from app.numbers import RESOLUTION

    spans = {p.spec.title: p.min_span for p in dash.views["bearing"].time_plots}
    assert spans == {"Coil current [A]": plots.SPAN_RESOLUTIONS * RESOLUTION["A"],
                     "Displacement [µm]": plots.SPAN_RESOLUTIONS * RESOLUTION["µm"],
                     "Supply power [W]": plots.SPAN_RESOLUTIONS * RESOLUTION["W"]}
    plot = dash.views["bearing"].time_plots[1]          # µm
    rng = np.random.default_rng(1)
    for _ in range(3 * plots.SHRINK_FRAMES):
        plot.fit_y(*(-500.0 + 1e-6 * np.sort(rng.standard_normal(2))))
    assert plot.y_range[0] < -500.04 and plot.y_range[1] > -499.96
    labels = plot.handle.axes[1]["values"]
    assert plot.handle.axes[1]["splits"] == plot.ticks and "−500" in labels
    assert all(len(s.split(".")[-1]) <= 2 for s in labels if "." in s), labels    # no nanometre digits
    for big in (True, False):                            # the ticks are kept in either look
        plot.style(big)
        assert plot.handle.axes[1]["splits"] == plot.ticks
    if "table" in dash.runs:
        dash.controls.system.value = "table"
        run_for(dash, 0.4)
        heave = dash.views["table"].time_plots[0]
        assert heave.spec.title.startswith("Heave") and heave.min_span == pytest.approx(0.1)
        assert heave.y_range[1] - heave.y_range[0] >= 0.1 and "−500" in heave.handle.axes[1]["values"]
        dash.controls.system.value = "bearing"
        run_for(dash, 0.05)


def test_y_range_keeps_the_recent_scale_then_shrinks_in_steps():
    """Issue 22 point 4, the policy every time plot uses (plots.YRange): after the ripple
    collapses (RC on) the old ±0.18 A stays on the axis for KEEP_S simulated seconds, then the
    range shrinks in visible steps (not in one jump) to the new data; a touchdown's −0.15 A
    leaves the axis the same way; a reset (time going back) forgets the kept extremes."""
    y = plots.YRange(0.01)
    t = [0.0]

    def run(lo, hi, seconds):
        seen = []
        for _ in range(int(seconds * 30)):
            t[0] += 1 / 30
            y.fit(lo, hi, t[0])
            seen.append((t[0], y.range))
        return seen

    run(-0.18, 0.18, 2.0)
    wide = y.range
    assert wide[0] < -0.18 and wide[1] > 0.18
    after = run(-0.015, 0.015, 5.0)
    assert all(r == wide for s, r in after if s < 2.0 + plots.KEEP_S - 0.05)     # the old scale, for KEEP_S
    ranges = list(dict.fromkeys(r for _, r in after))
    assert len(ranges) >= 3                                 # shrinking in steps, not one jump
    assert all(b[1] - b[0] < a[1] - a[0] for a, b in zip(ranges, ranges[1:]))
    assert ranges[-1][1] - ranges[-1][0] < 4 * 0.03        # in the end the ripple fills the chart
    run(-0.15, -0.10, 0.5)                                  # a touchdown, then levitating again
    assert y.range[0] < -0.15
    run(-0.015, 0.015, plots.KEEP_S + 3.0)
    assert y.range[0] > -0.05
    t[0] = 0.0                                              # a reset
    run(-0.15, 0.15, 0.1)
    t[0] = 0.0
    y.fit(-0.01, 0.01, 0.01)
    assert y._kept == [(0.01, -0.01, 0.01)]
