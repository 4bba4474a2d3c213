"""The whole rotor: the paper's model as its special case, closed forms, inertia from the drawing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import eig

from maglev_core.bearing import Simulator as BearingSimulator
from maglev_core.bearing import repetitive
from maglev_core.presets import load_preset
from maglev_core.rotor import Simulator, model, rc_tuning
from maglev_core.rotor import kernel as K
from maglev_core.rotor import scenario as rotor_scenario
from maglev_core.bearing import scenario as bearing_scenario


@pytest.fixture(scope="module")
def rotor_values():
    return dict(load_preset("xu2017-rotor").values)


@pytest.fixture(scope="module")
def bearing_values():
    return dict(load_preset("xu2017").values)


def test_special_case_equals_xu2017_traces(rotor_values, bearing_values):
    """Symmetric rotor, colocated sensors, equal channels, no tilt excitation: the 4-DOF run
    is the xu2017 run (cylindrical mode) to 1e-9, through the C_g + RC switch-on at 0.1 s."""
    v = dict(rotor_values, couple_unbalance_urad=0.0, runout_b_scale=1.0, runout_b_phase_deg=0.0,
             gimbal_rate_deg_s=0.0, enable_cross=False)
    tb, rb = bearing_scenario.run_scenario(bearing_values, 0.2)
    # cross-feedback off: the loop with RC is unstable at 200 Hz (a conical whirl the special case
    # never excites), so the scenario would hold RC off; the model's special case runs it as switched
    tr, rr = rotor_scenario.run_scenario(v, 0.2, guard_rc=False)
    for b_name, r_names in (("x_um", ("x_a_um", "x_b_um")), ("y_um", ("y_a_um", "y_b_um")),
                            ("ix_A", ("i_ax_A", "i_bx_A")), ("iy_A", ("i_ay_A", "i_by_A")),
                            ("ux_V", ("u_ax_V", "u_bx_V")), ("power_W", ("power_W",))):
        for r_name in r_names:
            np.testing.assert_allclose(tr[r_name], tb[b_name], rtol=0, atol=1e-9, err_msg=r_name)
    assert rr["metrics"]["after"] == pytest.approx(rb["metrics"]["after"], rel=1e-9, abs=1e-12)
    assert rr["metrics"]["settling_time_s"] == rb["metrics"]["settling_time_s"]


def test_rotor_preset_reproduces_paper_current_figures(rotor_values):
    """xu2017-rotor at 200 Hz: PID-only p-p 0.36 A, supply 0.49 → 0.24 A within 5 %. The preset's
    (chosen) 20 µrad couple unbalance adds the tilt's 1× current: p-p 0.386 A (+7 %) with it, 0.360 A
    without; the supply currents are its DC, untouched."""
    _, rep = rotor_scenario.run_scenario(rotor_values)
    m = rep["metrics"]
    assert rep["stable"] and not rep["touchdown"]
    assert m["before"]["pp_current_A"] == pytest.approx(0.36, rel=0.10)
    _, plain = rotor_scenario.run_scenario(dict(rotor_values, couple_unbalance_urad=0.0))
    assert plain["metrics"]["before"]["pp_current_A"] == pytest.approx(0.36, rel=0.05)
    assert m["before"]["supply_current_A"] == pytest.approx(0.49, rel=0.05)
    assert m["after"]["supply_current_A"] == pytest.approx(0.24, rel=0.05)
    assert m["power_saved_W"] == pytest.approx(7.0, rel=0.05)


def test_kernel_matches_python_reference(rotor_values):
    """The compiled loop and its plain-Python original agree (tilt excited, cross-feedback on)."""
    v = dict(rotor_values, couple_unbalance_urad=200.0, gimbal_rate_deg_s=3.0, enable_cross=True,
             runout_b_phase_deg=40.0, warmup_s=0.0)
    sim = Simulator(v)
    co, st, buf, grid = sim._co.copy(), sim._st.copy(), sim._buf.copy(), sim._grid_rows
    n = 300
    out_c = np.empty((n, len(K.COLUMNS)))
    out_p = np.empty((n, len(K.COLUMNS)))
    st_c, st_p = st.copy(), st.copy()
    K.run(n, co, st_c, buf.copy(), grid, out_c)
    K.run.py_func(n, co, st_p, buf.copy(), grid, out_p)
    np.testing.assert_allclose(out_c, out_p, rtol=1e-12, atol=1e-12)


def _quadratic_eig(m, g, k, c, omega):
    """Eigenvalues of M·q̈ + (C + Ω·G)·q̇ + K·q = 0."""
    n = m.shape[0]
    a = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(m, k), -np.linalg.solve(m, c + omega * g)]])
    return np.linalg.eigvals(a)


@pytest.mark.parametrize("speed_hz", [0.0, 100.0, 200.0, 400.0])
def test_free_rotor_on_springs_matches_closed_forms(rotor_values, speed_hz):
    """Rotor on the equivalent bearing springs: cylindrical √(2k/m) and the conical split
    J_t·ω² ∓ J_p·Ω·ω − k_θ = 0, from the model's mass, gyroscopic and plane matrices."""
    v = rotor_values
    k, _ = model.equivalent_stiffness(v)
    tb = model.plane_matrix(model.positions(v, "bearing"))
    kmat = k * tb.T @ tb
    ev = _quadratic_eig(model.mass_matrix(v), model.gyroscopic_matrix(v), kmat, np.zeros((4, 4)),
                        2 * math.pi * speed_hz)
    freqs = np.sort(np.abs(ev.imag[ev.imag > 0])) / (2 * math.pi)
    za, zb = model.positions(v, "bearing")
    cf = model.rigid_frequencies_hz(v["mass_kg"], v["transverse_inertia_kg_m2"], v["polar_inertia_kg_m2"],
                                    k, k, za, zb, speed_hz)
    expected = np.sort([cf["cylindrical_hz"]] * 2 + [cf["conical_forward_hz"], cf["conical_backward_hz"]])
    np.testing.assert_allclose(freqs, expected, rtol=1e-9)
    # the textbook numbers themselves (independent of the helper): J_t·ω² ∓ J_p·Ω·ω − k_θ = 0
    jt, jp, kt, w = v["transverse_inertia_kg_m2"], v["polar_inertia_kg_m2"], 2 * k * zb**2, 2 * math.pi * speed_hz
    for f, sign in ((cf["conical_forward_hz"], -1), (cf["conical_backward_hz"], +1)):
        om = 2 * math.pi * f
        assert jt * om**2 + sign * jp * w * om - kt == pytest.approx(0.0, abs=1e-6 * kt)
    assert cf["cylindrical_hz"] == pytest.approx(math.sqrt(2 * k / v["mass_kg"]) / (2 * math.pi))


def test_damped_non_spinning_rotor_matches_textbook(rotor_values):
    """With the PID's equivalent damping c per bearing and Ω = 0: s = −ζω_n ± jω_n√(1−ζ²) with
    ζ = c_tot/(2√(k_tot·m)) for the cylindrical and the tilt analogue for the conical mode."""
    v = rotor_values
    k, c = model.equivalent_stiffness(v)
    tb = model.plane_matrix(model.positions(v, "bearing"))
    c = 0.5 * c   # half the PID damping: the conical mode is then underdamped (ζ ≈ 0.56)
    ev = _quadratic_eig(model.mass_matrix(v), model.gyroscopic_matrix(v), k * tb.T @ tb, c * tb.T @ tb, 0.0)
    l = model.positions(v, "bearing")[1]
    m, jt = v["mass_kg"], v["transverse_inertia_kg_m2"]
    want = []
    for stiff, damp, inert in ((2 * k, 2 * c, m), (2 * k * l * l, 2 * c * l * l, jt)):
        wn = math.sqrt(stiff / inert)
        zeta = damp / (2 * math.sqrt(stiff * inert))
        want += [complex(-zeta * wn, wn * math.sqrt(1 - zeta**2))] * 2
    got = np.sort_complex(ev[ev.imag > 0])
    np.testing.assert_allclose(got, np.sort_complex(np.array(want)), rtol=1e-9)


@pytest.mark.parametrize("speed_hz", [10.0, 37.3, 200.0, 333.0, 400.0])
def test_closed_form_delay_equals_root_finder(rotor_values, speed_hz):
    dt = 1.0 / rotor_values["sample_rate_hz"]
    a, b = repetitive.lowpass_coefficients(rotor_values["omega_L_rad_s"], dt)
    want = repetitive.delay_samples(speed_hz, rotor_values["omega_L_rad_s"], dt)
    assert rc_tuning.delay_samples(speed_hz, a, b, dt) == pytest.approx(want, abs=1e-8)


def test_gimbal_rate_load_and_zero_power_offset(rotor_values):
    """A gimbal rate loads each bearing with ±J_p·Ω·ω_g/(z_B − z_A); with C_g the DC current
    goes to zero and the rotor tilts until the magnets carry it (x = ±F/k_x at each bearing)."""
    v = dict(rotor_values, gimbal_rate_deg_s=2.0, enable_rc=False, duration_s=1.5, enable_at_s=0.1)
    load = model.gimbal_bearing_load_N(v)
    assert load == pytest.approx(v["polar_inertia_kg_m2"] * 2 * math.pi * 200 * math.radians(2.0) / 0.26)
    tr, rep = rotor_scenario.run_scenario(v)
    assert rep["stable"]
    last = slice(-2000, None)
    kx, ki = v["position_stiffness_N_per_m"], v["current_stiffness_N_per_A"]
    g_off = model.gravity_force_N(v) / (2 * kx) * 1e6
    # moment J_p·Ω·ω_g on M_x: bearing B pushed +x, A −x by the same amount
    tilt_um = load / kx * 1e6
    assert np.mean(tr["x_b_um"][last]) - g_off == pytest.approx(-tilt_um, rel=0.05)
    assert np.mean(tr["x_a_um"][last]) - g_off == pytest.approx(tilt_um, rel=0.05)
    assert abs(np.mean(tr["i_bx_A"][last])) < 0.02 * load / ki
    # PID only: the currents carry it instead
    tr2, _ = rotor_scenario.run_scenario(dict(v, enable_cg=False))
    di = np.mean(tr2["i_bx_A"][last]) - np.mean(tr2["i_ax_A"][last])
    assert abs(di) == pytest.approx(2 * load / ki, rel=0.05)
