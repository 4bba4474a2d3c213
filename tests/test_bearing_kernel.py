"""The compiled sampled loop: against its plain-Python self, python-control, and its limits."""

import math

import control
import numpy as np
import pytest

from maglev_core.bearing import kernel as K
from maglev_core.bearing import plant, reference, repetitive
from maglev_core.bearing.simulator import Simulator, coefficients, pid_steady_state


def _fresh(values, st=None):
    co = coefficients(values)
    dt = 1.0 / values["sample_rate_hz"]
    st = pid_steady_state(values) if st is None else st
    return co, st, np.zeros((2, repetitive.buffer_length(dt)))


def test_compiled_loop_equals_plain_python_reference(xu2017):
    v = dict(xu2017, enable_at_s=0.005)  # cross the switch-on inside the run
    n = 400
    co, st_a, buf_a = _fresh(v)
    _, st_b, buf_b = _fresh(v)
    out_a, out_b = np.empty((n, len(K.COLUMNS))), np.empty((n, len(K.COLUMNS)))
    K.run(n, co, st_a, buf_a, out_a)
    K.run.py_func(n, co.copy(), st_b, buf_b, out_b)
    np.testing.assert_allclose(out_a, out_b, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(st_a, st_b, rtol=1e-12, atol=1e-15)


def test_pid_loop_matches_python_control_forced_response(xu2017):
    """PID only, no limits reached: the kernel is the linear sampled loop python-control builds."""
    v = dict(xu2017, enable_at_s=math.inf, current_limit_A=20.0, clearance_um=2000.0,
             runout2_um=0.0, runout3_um=0.0)
    dt = 1.0 / v["sample_rate_hz"]
    n = 3000
    co, st, buf = _fresh(v, K.new_state())  # from rest at the centre: gravity makes a transient
    out = np.empty((n, len(K.COLUMNS)))
    K.run(n, co, st, buf, out)

    loop = reference.pid_loop(v)
    ref = control.forced_response(loop, T=dt * np.arange(n), U=reference.pid_loop_inputs(v, n))
    np.testing.assert_allclose(out[:, 1] * 1e-6, ref.y[0], rtol=1e-7, atol=1e-12)
    np.testing.assert_allclose(out[:, 3], ref.y[1], rtol=1e-7, atol=1e-9)


def test_runs_are_deterministic(xu2017):
    a = Simulator(xu2017).advance(3000)
    b = Simulator(xu2017).advance(3000)
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])


@pytest.mark.parametrize("overrides", [
    {"kp": 5.0, "kd": 0.01, "ki": 500.0},          # far too stiff: sampled loop unstable
    {"kp": 0.0, "kd": 0.0, "ki": 0.0},             # no control: negative stiffness wins
    {"krc": 5.0, "kg": 5000.0},                    # low-power parts far outside their ranges
    {"kd": 0.0},                                   # no damping
])
@pytest.mark.parametrize("sample_rate_hz", [2000.0, 20000.0])
def test_any_gains_stay_bounded_and_what_happened_is_reported(xu2017, overrides, sample_rate_hz):
    sim = Simulator(dict(xu2017, warmup_s=0.0, sample_rate_hz=sample_rate_hz, **overrides))
    tr = sim.advance(int(0.5 * sample_rate_hz))
    for key, arr in tr.items():
        assert np.all(np.isfinite(arr)), key
    status = sim.status()
    assert status["touchdown"] or status["saturated"]
    r = np.hypot(tr["x_um"], tr["y_um"])
    assert r.max() < 2.0 * xu2017["clearance_um"]  # contact holds the rotor at the backup bearing
    assert np.max(np.abs(tr["ix_A"])) <= xu2017["current_limit_A"] * 1.001


def test_no_control_means_touchdown(xu2017):
    sim = Simulator(dict(xu2017, warmup_s=0.0, kp=0.0, ki=0.0, kd=0.0))
    tr = sim.advance(4000)
    assert sim.status()["touchdown"]
    assert np.hypot(tr["x_um"], tr["y_um"])[-1] == pytest.approx(xu2017["clearance_um"], abs=20.0)


def test_speed_change_retunes_the_delay_at_the_next_step(xu2017):
    sim = Simulator(xu2017)
    sim.advance(100)
    sim.set("speed_hz", 150.0)
    sim.advance(1)
    expected = repetitive.delay_samples(150.0, xu2017["omega_L_rad_s"], sim.dt_s)
    assert sim.status()["rc_delay_samples"] == pytest.approx(expected, rel=1e-12)


def test_slider_change_continues_the_run_without_reset(xu2017):
    sim = Simulator(xu2017)
    a = sim.advance(500)
    sim.set("kp", 0.5)
    b = sim.advance(500)
    assert b["t_s"][0] == pytest.approx(a["t_s"][-1] + sim.dt_s)
    assert abs(b["x_um"][0] - a["x_um"][-1]) < 1.0  # state carried over, no jump


def test_sample_rate_change_keeps_the_rotor_state(xu2017):
    sim = Simulator(xu2017)
    a = sim.advance(2000)
    sim.set("sample_rate_hz", 10000.0)
    b = sim.advance(2000)
    assert sim.dt_s == pytest.approx(1e-4)
    assert b["t_s"][0] == pytest.approx(a["t_s"][-1] + 5e-5)
    assert abs(b["x_um"][0] - a["x_um"][-1]) < 1.0
    assert not sim.status()["touchdown"]


def test_switching_a_block_off_clears_its_memory(xu2017):
    sim = Simulator(dict(xu2017, enable_at_s=0.0))
    tr_on = sim.advance(int(0.2 * 20000))
    assert abs(np.mean(tr_on["ix_A"][-1000:])) < 0.005      # C_g + RC: no DC current
    sim.set("enable_cg", False)
    sim.set("enable_rc", False)
    tr_off = sim.advance(int((0.4 + xu2017["switch_ramp_s"]) * 20000))   # switched off while running: ramped (issue 8)
    assert not sim.status()["cg_active"] and not sim.status()["rc_active"]
    # back to PID only: the DC current returns to carrying gravity
    assert np.mean(tr_off["ix_A"][-2000:]) == pytest.approx(plant.dc_current_A(xu2017), rel=0.03)
