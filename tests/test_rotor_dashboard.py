"""Issue 12 in the dashboard: the whole rotor as a machine (selectable, its presets), the 3D tilt
with both bearing ends moving independently, an orbit per bearing, controls it does not run shown
disabled with their reason, the live Campbell job, and every step of the rotor's tour doing what
its text claims (applied with its *apply* button, in order, as a student follows it)."""

from __future__ import annotations

import numpy as np
import pytest

viser = pytest.importorskip("viser")

from polling import CEILING_S  # noqa: E402
from servers import unstarted_dashboard  # noqa: E402
from test_tour import apply, contact_span_s, last, take_step, watch  # noqa: E402

from app import campbell_job, tours  # noqa: E402
from app.analysis_worker import AnalysisWorker  # noqa: E402
from app.campbell_panel import CampbellPanel  # noqa: E402
from app.meshes import BEARING_X  # noqa: E402
from app.view_rotor import UNAVAILABLE  # noqa: E402
from maglev_core.presets import load_preset  # noqa: E402
from maglev_core.rotor.params import NOT_RUN  # noqa: E402


@pytest.fixture(scope="module")
def dash():
    with unstarted_dashboard("xu2017-rotor") as d:
        yield d


def fresh(d) -> None:
    d.sim.command("system", "rotor")
    d.sim.command("paper_values")
    d.sim.tick(0.0)


def test_the_rotor_is_a_machine_with_its_own_presets(dash):
    d = dash
    fresh(d)
    assert {"bearing", "table", "rotor"} <= set(d.controls.system.options)
    assert d.sim.active == "rotor" and d.views["rotor"].scene.frame.visible
    # the bearing's view: hidden, or not built yet (a view is built when it is first shown)
    assert "bearing" not in d.views or not d.views["bearing"].scene.frame.visible
    assert tuple(d.controls.preset.options) == ("xu2017-rotor",)
    d.sim.command("system", "bearing")
    d.sim.tick(0.05)
    assert "xu2017-rotor" not in d.controls.preset.options and not d.views["rotor"].scene.frame.visible
    d.sim.command("system", "rotor")
    d.sim.tick(0.05)
    assert tuple(d.controls.preset.options) == ("xu2017-rotor",) and d.views["rotor"].scene.frame.visible
    assert not d.views["bearing"].scene.frame.visible


def test_the_rotor_tilts_in_3d_and_each_bearing_has_its_orbit(dash):
    d = dash
    fresh(d)
    view = d.views["rotor"]
    watch(d, 0.3)
    ends0 = [e.copy() for e in view.scene.drawn_ends_m]
    d.sim.set_param("rotor", "gimbal_rate_deg_s", 2.86)
    tr = watch(d, 1.5)
    dt = d.runs["rotor"].sim.dt_s
    xa, xb = np.mean(last(tr, "x_a_um", dt)), np.mean(last(tr, "x_b_um", dt))
    assert xa - xb > 40.0                       # the gyroscopic moment tilts the rotor (C_g: no DC current)
    ends = view.scene.drawn_ends_m
    along = [float(np.dot(e - e0, BEARING_X)) for e, e0 in zip(ends, ends0)]
    ex = view.scene.exaggeration
    # drawn = real × exaggeration, at each end on its own (A up, B down along the bearing's x)
    assert along[0] == pytest.approx((xa - 60.5) * 1e-6 * ex, rel=0.2)
    assert along[1] == pytest.approx((xb - 60.5) * 1e-6 * ex, rel=0.2)
    w, x, y, z = view.scene.rotor.wxyz
    axis = np.array([w * w + x * x - y * y - z * z, 2 * (x * y + w * z), 2 * (x * z - w * y)])   # R · e_x
    tilt = (ends[1] - ends[0]) / (view.scene.z_bearing_m[1] - view.scene.z_bearing_m[0])
    assert np.allclose(axis[1:] / axis[0], tilt[1:], atol=1e-6) and np.linalg.norm(tilt) > 1e-4
    # an orbit per bearing: the 3D insets and the plots, each with its own trail
    dots = {e: np.array(o.dot.position) - o.centre for e, o in view.scene.orbits.items()}
    assert not np.allclose(dots["A"], dots["B"], atol=1e-4)
    assert "bearing A" in view.scene.orbits["A"].label.text and "bearing B" in view.scene.orbits["B"].label.text
    assert f"×{ex:,.0f}" in view.scene.orbits["A"].label.text          # the exaggeration stated on screen
    ax_, bx_ = view.scene.tilt.ends_um["x"]       # the side view of the axis: A up, B down in x
    assert ax_ - bx_ > 40.0 and "tilt x -2" in view.scene.tilt.label.text
    assert [o.handle.label.split(":")[0] for o in view.orbits.values()] == ["Orbit at bearing A", "Orbit at bearing B"]
    d.sim.set_param("rotor", "gimbal_rate_deg_s", 0.0)
    d.sim.tick(0.0)


def test_what_the_rotor_does_not_run_is_disabled_with_its_reason(dash):
    view = dash.views["rotor"]
    assert {"scenario", "runup_rate_hz_s", "rc_fade_s"} <= set(UNAVAILABLE)
    assert set(NOT_RUN) <= set(UNAVAILABLE)
    for name in UNAVAILABLE:
        assert view.controls.handles[name].disabled, name
    # the rotor kernel runs the bearing's notch and supervisor blocks: their controls are live
    for name in ("gimbal_rate_deg_s", "enable_cross", "cross_velocity_gain", "cross_disp_gain_Nm_s_per_rad",
                 "speed_hz", "kp", "enable_notch", "notch_hz", "notch_track_order", "switch_ramp_s",
                 "liftoff_logic", "liftoff_hold_s"):
        assert name not in UNAVAILABLE and not view.controls.handles[name].disabled, name
    # a page that sends a value anyway is refused (the guard), the simulation never sees it
    h = view.controls.handles["scenario"]
    assert "run-up" in dash.guard.refusal(h, {"value": "run-up"})


def test_campbell_job_marks_the_speed_and_the_unstable_stretch():
    v = dict(load_preset("xu2017-rotor").values)
    r = campbell_job.rotor_campbell(v)
    # the preset as switched (RC on, cross-feedback on): unstable outside RC's band (144.4–286.1 Hz)
    # on the 20 Hz grid; the set 200 Hz is inside it
    (lo, hi), (lo2, hi2) = r["unstable_stretches_hz"]
    assert lo == 0.0 and 124.0 < hi < 144.5 and 286.0 < lo2 < 306.5 and hi2 == 400.0
    assert r["at_speed"]["stable"] and r["rc"]
    assert r["blocks"] == "PID + C_g + RC + cross-feedback"
    off = campbell_job.rotor_campbell(dict(v, enable_cross=False, enable_rc=False))
    (lo, hi), = off["unstable_stretches_hz"]
    assert 118.2 < lo < 135.0 and hi == 400.0            # the boundary 118.2 Hz lies in the first grid step
    at300 = campbell_job.rotor_campbell(dict(v, enable_cross=False, enable_rc=False, speed_hz=300.0))
    assert not at300["recomputed"] and not at300["at_speed"]["stable"]     # only the marker moved
    worst = max(at300["at_speed"]["modes"], key=lambda m: m["growth_per_s"])
    assert (worst["shape"], worst["whirl"]) == ("conical", "backward") and worst["growth_per_s"] > 20.0
    green = np.all(at300["image"] == campbell_job.MARKER_RGB, axis=2).sum(axis=0)
    green200 = np.all(off["image"] == campbell_job.MARKER_RGB, axis=2).sum(axis=0)
    assert np.argmax(green) > np.argmax(green200) + 50    # the marker moved right with the speed


def test_campbell_panel_live_from_the_analysis_process():
    """The panel as the dashboard runs it: values to the worker's child process, picture back."""
    import viser as _viser

    from servers import free_port

    server = _viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    worker = AnalysisWorker()
    try:
        folder = server.gui.add_folder("campbell")
        panel = CampbellPanel(server.gui, folder, worker)
        worker.start()
        # without cross-feedback, RC on at 170 Hz (below RC's 187–357 Hz band): the RC guard holds RC
        # off, and the loop as it runs (PID + C_g, unstable above 118 Hz) loses its backward whirl
        v = dict(load_preset("xu2017-rotor").values, enable_cross=False, speed_hz=170.0)
        worker.submit("rotor", v)
        assert worker.wait_idle("rotor", timeout=CEILING_S)
        panel.update(v)
        text = panel.caption.content
        assert "unstable at 170 Hz" in text and "conical backward whirl" in text and "UNSTABLE SPEEDS" in text
        assert "RC HELD OFF" in text and "RC-loop" not in text.split("  \n")[1]
        assert "**PID + C_g + RC**" in text
        first = panel.image.image
        v = dict(v, enable_rc=False, speed_hz=100.0)
        worker.submit("rotor", v)
        assert worker.wait_idle("rotor", timeout=CEILING_S)
        panel.update(v)
        assert "stable at 100 Hz" in panel.caption.content and "**PID + C_g**" in panel.caption.content
        v2 = dict(v, speed_hz=300.0)
        worker.submit("rotor", v2)
        assert worker.wait_idle("rotor", timeout=CEILING_S)
        panel.update(v2)
        assert "unstable at 300 Hz" in panel.caption.content and "conical backward" in panel.caption.content
        assert panel.image.image is not first
    finally:
        worker.stop()
        server.stop()


def test_rotor_tour(dash):
    d = dash
    fresh(d)
    watch(d, 0.6)
    dt = d.runs["rotor"].sim.dt_s
    steps = tours.ROTOR
    chans = ("i_ax_A", "i_ay_A", "i_bx_A", "i_by_A")

    def pp(tr):
        return max(np.ptp(last(tr, c, dt)) for c in chans)

    def mean(tr, key):
        return float(np.mean(last(tr, key, dt)))

    # 1 the whole rotor at the paper's values, cross-feedback on
    tr = take_step(d, "rotor", 0)
    assert not tr["contact"].any()
    assert all(mean(tr, k) == pytest.approx(60.5, abs=3.0) for k in ("x_a_um", "y_a_um", "x_b_um", "y_b_um"))
    assert pp(tr) < 0.05 and mean(tr, "supply_A") == pytest.approx(0.24, abs=0.01)
    camp = campbell_job.rotor_campbell(d.runs["rotor"].values)      # the step's claim: shaded below ≈ 140, above ≈ 290 Hz
    (lo, hi), (lo2, hi2) = camp["unstable_stretches_hz"]
    assert lo == 0.0 and 124.0 < hi < 144.5 and 286.0 < lo2 < 306.5 and camp["at_speed"]["stable"]
    # 2 gimbal rate: the rotor tilts, A and B part (DC currents stay at zero)
    tr = take_step(d, "rotor", 1)
    assert mean(tr, "x_a_um") == pytest.approx(88.0, abs=5.0) and mean(tr, "x_b_um") == pytest.approx(33.0, abs=5.0)
    assert all(abs(mean(tr, c)) < 0.01 for c in chans) and not tr["contact"].any()
    # 3 PID + C_g without cross-feedback at 100 Hz, no reset (RC ramps out): a brief touch at backup A
    # when the gimbal moment stops, then it holds
    t_before = d.runs["rotor"].sim.t_s
    apply(d, "rotor", 2)
    assert not steps[2].reset and d.runs["rotor"].sim.t_s >= t_before     # no reset
    tr = watch(d, steps[2].watch_s)
    span = contact_span_s(tr)
    assert span is None or span[1] < 0.1
    assert pp(tr) == pytest.approx(0.36, abs=0.04)
    assert d.runs["rotor"].sim.status()["rc_weight"] == 0.0
    camp = campbell_job.rotor_campbell(d.runs["rotor"].values)      # what the Campbell panel shows
    assert 118.2 < camp["unstable_stretches_hz"][0][0] < 135.0 and camp["at_speed"]["stable"]
    # 4 spin up to 200 Hz: the backward conical whirl grows, touchdown within 0.5 s
    tr = take_step(d, "rotor", 3)
    span = contact_span_s(tr)
    assert span is not None and span[0] < 0.5
    # 5 cross-feedback: lifts off at once and settles
    tr = take_step(d, "rotor", 4)
    span = contact_span_s(tr)
    assert span is None or span[1] < 0.1
    assert all(mean(tr, k) == pytest.approx(60.5, abs=3.0) for k in ("x_a_um", "x_b_um"))
    # with the displacement cross-feedback (k_d = −10) PID + C_g + cross-feedback holds at every speed
    assert campbell_job.rotor_campbell(d.runs["rotor"].values)["unstable_stretches_hz"] == []
    # 6 RC on at 200 Hz: the paper's figures again
    tr = take_step(d, "rotor", 5)
    assert not tr["contact"].any() and pp(tr) < 0.05 and mean(tr, "supply_A") == pytest.approx(0.24, abs=0.01)
