"""The notch in the whole-rotor kernel (issues 9 and 12): the bearing's block, per channel, with
the same law and bumpless switching, fixed or speed-tracking centre.

The bearing's notch is checked against python-control (tests/test_bearing_notch.py); here the
rotor's channels are checked against the bearing's notch — through the special case, where the
4-DOF run must equal the xu2017 run with the same notch — and the run-up's per-sample retuning
against the notch's own coefficients."""

from __future__ import annotations

import subprocess
import sys

import control
import numpy as np
import pytest

from maglev_core.bearing import notch
from maglev_core.bearing import scenario as bearing_scenario
from maglev_core.presets import load_preset
from maglev_core.rotor import Simulator, chain
from maglev_core.rotor import kernel as K
from maglev_core.rotor import scenario as rotor_scenario
from maglev_core.rotor.params import NOT_RUN

SPECIAL = dict(couple_unbalance_urad=0.0, runout_b_scale=1.0, runout_b_phase_deg=0.0, gimbal_rate_deg_s=0.0,
               enable_cross=False)


@pytest.fixture(scope="module")
def rotor_values():
    return dict(load_preset("xu2017-rotor").values)


@pytest.mark.parametrize("notch_values", [dict(notch_track_order=0.0, notch_hz=800.0, notch_depth_db=30.0),
                                          dict(notch_track_order=2.0, notch_width_hz=40.0, notch_depth_db=20.0)],
                         ids=["fixed-800Hz", "tracking-2x"])
def test_rotor_notch_equals_the_bearing_notch_in_the_special_case(rotor_values, notch_values):
    """Each rotor channel runs the bearing's notch: the 4-DOF run with the notch on equals the
    xu2017 run with the same notch to 1e-9, through the C_g + RC switch-on at 0.1 s. (Not with a
    1× notch at 200 Hz: that loop is unstable, growing ≈ 26 /s in both kernels, so two runs part
    from their round-off.)"""
    nv = dict(enable_notch=True, **notch_values)
    tb, _ = bearing_scenario.run_scenario(dict(load_preset("xu2017").values, **nv), 0.15)
    # (SPECIAL has no cross-feedback: RC's loop is unstable at 200 Hz, run as switched all the same)
    tr, _ = rotor_scenario.run_scenario(dict(rotor_values, **SPECIAL, **nv), 0.15, guard_rc=False)
    for b_name, r_names in (("ux_V", ("u_ax_V", "u_bx_V")), ("uy_V", ("u_ay_V", "u_by_V")),
                            ("ix_A", ("i_ax_A", "i_bx_A")), ("x_um", ("x_a_um", "x_b_um"))):
        for r_name in r_names:
            np.testing.assert_allclose(tr[r_name], tb[b_name], rtol=0, atol=1e-9, err_msg=r_name)
    off, _ = rotor_scenario.run_scenario(dict(rotor_values, **SPECIAL), 0.15, guard_rc=False)
    assert np.max(np.abs(off["u_ax_V"] - tr["u_ax_V"])) > 1e-3     # and the notch did act


def test_the_notch_is_offered_and_run(rotor_values):
    assert not any(name.startswith("notch") or name == "enable_notch" for name in NOT_RUN)
    assert "notch" in chain.enabled(dict(rotor_values, enable_notch=True))
    out = subprocess.run([sys.executable, "-m", "maglev_core", "simulate", "xu2017-rotor",
                          "--set", "enable_notch=true", "--duration", "0.01"],
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr


def test_switching_the_notch_is_bumpless(rotor_values):
    sim = Simulator(dict(rotor_values, notch_track_order=2.0))
    sim.advance(int(0.3 / sim.dt_s))
    sim.set("enable_notch", True)
    tr = sim.advance(int(0.2 / sim.dt_s))
    du = np.abs(np.diff(tr["u_ax_V"]))
    assert sim.status()["notch_active"] and du[:5].max() < 5 * np.median(du)
    sim.set("enable_notch", False)
    tr = sim.advance(int(0.2 / sim.dt_s))
    assert not sim.status()["notch_active"] and not tr["contact"].any()


@pytest.mark.parametrize("speed_hz", [12.0, 137.5, 200.0, 399.0])
def test_runup_retuning_matches_the_notch_coefficients(rotor_values, speed_hz):
    """The kernel's compiled per-sample retuning (notch.biquad) equals notch.coefficients, and both
    are python-control's prewarped Tustin notch."""
    v = dict(rotor_values, notch_track_order=2.0, speed_hz=speed_hz)
    dt = 1.0 / v["sample_rate_hz"]
    want = notch.coefficients(v, dt)[:5]
    f0 = notch.centre_hz(v, dt)
    got = notch.biquad(f0, v["notch_width_hz"], v["notch_depth_db"], dt)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
    w0 = 2 * np.pi * f0
    ref = control.sample_system(notch.continuous_tf(v), dt, "tustin", prewarp_frequency=w0)
    num, den = ref.num[0][0] / ref.den[0][0][0], ref.den[0][0] / ref.den[0][0][0]
    np.testing.assert_allclose(got, [*num, *den[1:]], rtol=1e-9, atol=1e-12)


def test_kernel_with_tracking_notch_in_a_runup_matches_python_reference(rotor_values):
    v = dict(rotor_values, enable_notch=True, notch_track_order=1.0, couple_unbalance_urad=200.0, warmup_s=0.0,
             runup_start_hz=150.0, runup_top_hz=160.0, enable_at_s=0.0)
    sim = Simulator(v, ramp=True)
    co, st, buf, grid = sim._co.copy(), sim._st.copy(), sim._buf.copy(), sim._grid_rows
    n = 400
    out_c = np.empty((n, len(K.COLUMNS)))
    out_p = np.empty((n, len(K.COLUMNS)))
    K.run(n, co, st.copy(), buf.copy(), grid, out_c)
    K.run.py_func(n, co, st.copy(), buf.copy(), grid, out_p)
    np.testing.assert_allclose(out_c, out_p, rtol=1e-10, atol=1e-10)
    assert out_c[-1, 14] > 150.0                       # the speed did ramp
