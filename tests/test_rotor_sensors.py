"""Sensors where they are drawn (issue 24 point 2): 28 mm inboard of the actuators, and the
controller's map of the two sensor planes' signals to the bearing planes.

The stability limit of the non-collocated loop is checked against a closed loop written here
from scratch (the rigid rotor's equations, its exact ZOH by scipy's expm, the kernel's PID and
C_g difference equations per channel), not through ``analysis.rotor.closed_loop``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import expm

from maglev_core.analysis.rotor import campbell
from maglev_core.presets import load_preset
from maglev_core.rotor import model
from maglev_core.rotor import scenario as rotor_scenario


@pytest.fixture(scope="module")
def v():
    return dict(load_preset("xu2017-rotor").values)


def _independent_max_z(v: dict, speed_hz: float, transform: bool, cg: bool) -> float:
    """max |z| of the sampled loop: 4-DOF rigid rotor + amplifiers, per channel PID (+ C_g) on the
    sensor signals at z = ±0.102 m, optionally interpolated to the bearing planes first."""
    m, jt, jp = v["mass_kg"], v["transverse_inertia_kg_m2"], v["polar_inertia_kg_m2"]
    ki, kx, ww = v["current_stiffness_N_per_A"], v["position_stiffness_N_per_m"], v["amp_bandwidth_rad_s"]
    ks, kw, dt = v["sensor_gain_V_per_m"], v["amp_gain_A_per_V"], 1.0 / v["sample_rate_hz"]
    zb, zs = (v["bearing_a_z_m"], v["bearing_b_z_m"]), (v["sensor_a_z_m"], v["sensor_b_z_m"])
    w = 2 * math.pi * speed_hz
    # displacement at plane z of channel (end j, axis a) in q = [x, y, φx, φy]
    def rows(z):
        t = np.zeros((4, 4))
        for c, (j, a) in enumerate(((0, 0), (0, 1), (1, 0), (1, 1))):
            t[c, a], t[c, 2 + a] = 1.0, z[j]
        return t
    tb, ts = rows(zb), rows(zs)
    mm = np.diag([m, m, jt, jt])
    g = np.zeros((4, 4))
    g[2, 3], g[3, 2] = jp, -jp
    ac = np.zeros((12, 12))
    ac[:4, 4:8] = np.eye(4)
    ac[4:8, :4] = np.linalg.solve(mm, kx * tb.T @ tb)
    ac[4:8, 4:8] = -w * np.linalg.solve(mm, g)
    ac[4:8, 8:] = np.linalg.solve(mm, ki * tb.T)
    ac[8:, 8:] = -ww * np.eye(4)
    bc = np.zeros((12, 4))
    bc[8:] = ww * np.eye(4)
    big = expm(np.block([[ac, bc], [np.zeros((4, 16))]]) * dt)
    ad, bd = big[:12, :12], big[:12, 12:]
    # what the controller sees (V): the sensor readings, or their straight line through both planes
    # evaluated at the bearing planes
    meas = ts
    if transform:
        x_c = np.zeros((4, 4))      # per channel: reading at the bearing plane from the two sensors of its axis
        for c, (j, a) in enumerate(((0, 0), (0, 1), (1, 0), (1, 1))):
            ca, cb = a, 2 + a       # channel indices of sensors A and B on this axis
            z = zb[j]
            x_c[c, ca] = (zs[1] - z) / (zs[1] - zs[0])
            x_c[c, cb] = (z - zs[0]) / (zs[1] - zs[0])
        meas = x_c @ ts
    s = ks * np.hstack([meas, np.zeros((4, 8))])     # 4 × 12
    cur = np.hstack([np.zeros((4, 8)), np.eye(4)])
    tau = 1.0 / (2 * math.pi * v["kd_filter_hz"])
    alpha = tau / (tau + dt)
    kp, ki_dt, kd_dt, kg_dt = v["kp"], v["ki"] * dt, v["kd"] / dt, (v["kg"] * dt if cg else 0.0)
    # states: x (12), gi (4), integ (4), deriv (4), e_prev (4); per sample, as the kernel:
    # gi' = gi + kg·h·i; e = −s + gi'; integ' = integ + k_I·h·e; deriv' = α·deriv + (1−α)·k_D/h·(e − e_prev)
    # u = k_p·e + integ' + deriv'; x' = Ad·x + Bd·k_w·u
    n = 28
    I4 = np.eye(4)
    sl = {"x": slice(0, 12), "gi": slice(12, 16), "int": slice(16, 20), "der": slice(20, 24), "ep": slice(24, 28)}
    gi_new = np.zeros((4, n))
    gi_new[:, sl["gi"]] = I4
    gi_new[:, sl["x"]] += kg_dt * cur
    e = -np.hstack([s, np.zeros((4, 16))]) + gi_new
    int_new = np.zeros((4, n))
    int_new[:, sl["int"]] = I4
    int_new += ki_dt * e
    der_new = np.zeros((4, n))
    der_new[:, sl["der"]] = alpha * I4
    ep = np.zeros((4, n))
    ep[:, sl["ep"]] = I4
    der_new += (1 - alpha) * kd_dt * (e - ep)
    u = kp * e + int_new + der_new
    a = np.zeros((n, n))
    a[sl["x"], sl["x"]] = ad
    a[sl["x"]] += bd @ (kw * u)
    a[sl["gi"]], a[sl["int"]], a[sl["der"]], a[sl["ep"]] = gi_new, int_new, der_new, e
    z = np.linalg.eigvals(a)
    if not cg:      # without C_g its four states are constants nothing drives: z = 1 exactly, not modes
        z = z[np.argsort(np.abs(z - 1.0))][4:]
    return float(np.max(np.abs(z)))


def _limit(f, lo=0.0, hi=400.0, step=5.0, tol=0.05) -> float | None:
    prev = lo
    for sp in np.arange(lo, hi + 1e-9, step):
        if not f(float(sp)):
            a, b = prev, float(sp)
            while b - a > tol:
                mid = 0.5 * (a + b)
                a, b = (mid, b) if f(mid) else (a, mid)
            return b
        prev = float(sp)
    return None


@pytest.mark.parametrize("transform,cg", [(False, False), (False, True), (True, False), (True, True)])
def test_non_collocated_limit_equals_an_independent_eigenvalue_computation(v, transform, cg):
    """Sensors as drawn: the speed at which PID (+ C_g) loses stability, from the project's loop
    (campbell.stability_boundary_hz) and from the loop built here, agree to 0.3 Hz."""
    vv = dict(v, sensors_collocated=False, sensor_transform=transform, enable_cg=cg, enable_rc=False,
              enable_cross=False, enable_notch=False, compute_delay_samples=0)
    assert not vv["sensors_collocated"] and vv["sensor_a_z_m"] == pytest.approx(-0.102)
    ours = campbell.stability_boundary_hz(vv, cross=False)
    theirs = _limit(lambda sp: _independent_max_z(vv, sp, transform, cg) < 1.0)
    assert ours is not None and theirs is not None
    assert ours == pytest.approx(theirs, abs=0.3)
    # and what they are: Table 1 on the drawn rotor fails at 86 Hz (PID) / 44 Hz (PID + C_g); the
    # map to the bearing planes restores the collocated loop's 211 / 118 Hz
    want = {(False, False): 85.9, (False, True): 44.3, (True, False): 211.0, (True, True): 118.2}[(transform, cg)]
    assert ours == pytest.approx(want, abs=0.5)


def test_the_map_makes_the_drawn_rotor_the_collocated_one(v):
    """A rigid rotor: the straight line through the two sensor readings is exact, so with the map
    the kernel's traces equal those of sensors in the bearing planes (to round-off), and the
    linear loop has the same poles."""
    drawn = dict(v, sensors_collocated=False, sensor_transform=True, duration_s=0.3)
    paper = dict(v, sensors_collocated=True, sensor_transform=False, duration_s=0.3)
    a, _ = rotor_scenario.run_scenario(drawn)
    b, _ = rotor_scenario.run_scenario(paper)
    for k in ("x_a_um", "y_b_um", "i_ax_A", "u_by_V"):
        np.testing.assert_allclose(a[k], b[k], rtol=1e-9, atol=1e-9 * np.max(np.abs(b[k])))
    m2 = model.sensor_map_2x2(drawn)
    assert m2.sum(axis=1) == pytest.approx([1.0, 1.0])            # a common runout passes unchanged
    np.testing.assert_allclose(m2 @ np.array([-0.102, 0.102]), [-0.13, 0.13])
    assert np.array_equal(model.sensor_map_2x2(dict(drawn, sensor_transform=False)), np.eye(2))


def test_the_preset_has_the_sensors_as_drawn_and_holds_200_hz(v):
    """Default: sensors as drawn, their signals mapped to the bearing planes; the paper's
    scenario levitates at 200 Hz with its current figures. Without the map (Table 1 on the drawn
    rotor) it does not: PID alone is already unstable above 86 Hz."""
    assert not v["sensors_collocated"] and v["sensor_transform"]
    _, rep = rotor_scenario.run_scenario(v)
    assert rep["stable"] and not rep["touchdown"]
    assert rep["metrics"]["after"]["supply_current_A"] == pytest.approx(0.24, rel=0.05)
    _, raw = rotor_scenario.run_scenario(dict(v, sensor_transform=False, duration_s=0.5))
    assert not raw["stable"]


def test_the_derivative_filters_real_cut_off_is_stated():
    """kd_filter_hz = 5 kHz at 20 kHz sampling: the backward-Euler pole sits at 3.0 kHz (docs/models.md)."""
    from maglev_core.bearing import pid

    assert pid.effective_cutoff_hz(5000.0, 5e-5) == pytest.approx(3003.0, abs=5.0)
    assert pid.effective_cutoff_hz(100.0, 5e-5) == pytest.approx(100.0, rel=0.02)   # τ ≫ h: as the parameter
