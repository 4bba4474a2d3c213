"""Each controller block and the plant against an independent reference."""

import math

import control
import numpy as np
import pytest

from maglev_core.bearing import integral_feedback, pid, plant, repetitive

DT = 1.0 / 20000


def test_zoh_plant_matches_python_control(xu2017):
    a, b, c, d = plant.state_space(xu2017)
    ref = control.sample_system(control.ss(a, b, c, d), DT, method="zoh")
    ad, bd = plant.discretize(xu2017, DT)
    np.testing.assert_allclose(ad, ref.A, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(bd, ref.B, rtol=1e-12, atol=1e-16)


def test_hand_checkable_steady_states(xu2017):
    g = math.sqrt(2) / 2 * 15.7 * 9.81
    assert plant.dc_current_A(xu2017) == pytest.approx(g / (2 * 220), rel=1e-12)
    assert plant.dc_current_A(xu2017) == pytest.approx(0.2475, abs=5e-4)
    assert plant.zero_power_offset_um(xu2017) == pytest.approx(1e6 * g / (2 * 9e5), rel=1e-12)
    assert plant.zero_power_offset_um(xu2017) == pytest.approx(60.5, abs=0.1)


def _run_scalar_block(stepper, e):
    out = np.empty_like(e)
    for k, ek in enumerate(e):
        out[k] = stepper(ek)
    return out


def test_pid_step_matches_its_transfer_function():
    rng = np.random.default_rng(1)
    e = rng.normal(size=400)
    kp, ki, kd, fd = 0.4, 8.7, 0.00062, 5000.0
    c = pid.coefficients(kp, ki, kd, fd, DT)
    state = {"e": 0.0, "i": 0.0, "d": 0.0}

    def stepper(ek):
        u, state["i"], state["d"] = pid.step(ek, state["e"], state["i"], state["d"], *c, 1e9)
        state["e"] = ek
        return u

    got = _run_scalar_block(stepper, e)
    ref = control.forced_response(pid.transfer_function(kp, ki, kd, fd, DT), T=np.arange(e.size) * DT, U=e).y[0]
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12)


def test_pid_derivative_pole_is_inside_the_unit_circle():
    tf = pid.transfer_function(0.4, 8.7, 0.00062, 5000.0, DT)
    poles = control.poles(tf)
    assert np.all(np.abs(poles) <= 1 + 1e-12)
    assert not np.any(np.isclose(poles, -1.0))


def test_pid_integrator_is_clamped():
    c = pid.coefficients(0.0, 1000.0, 0.0, 5000.0, DT)
    integ = 0.0
    for _ in range(10000):
        _, integ, _ = pid.step(1.0, 1.0, integ, 0.0, *c, 2.0)
    assert integ == 2.0


def test_integral_feedback_matches_its_transfer_function():
    rng = np.random.default_rng(2)
    i = rng.normal(size=300)
    state = [0.0]

    def stepper(ik):
        state[0] = integral_feedback.step(ik, state[0], 500.0 * DT, 1e9)
        return state[0]

    got = _run_scalar_block(stepper, i)
    ref = control.forced_response(integral_feedback.transfer_function(500.0, DT),
                                  T=np.arange(i.size) * DT, U=i).y[0]
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12)


def test_eq14_closed_form():
    # T_p = 2π/Ω·(1 − arctan(Ω/ω_L)/2π), Ω = 2π·200, ω_L = 1e4 (Table 1)
    w = 2 * math.pi * 200
    expected = (2 * math.pi - math.atan(w / 1e4)) / w
    assert repetitive.delay_seconds_continuous(200.0, 1e4) == pytest.approx(expected, rel=1e-14)
    # and it satisfies eq. 13: F_L(jΩ)·e^(−jΩT_p) has phase −2π (i.e. zero)
    fl = 1e4 / (1j * w + 1e4)
    assert np.angle(fl * np.exp(-1j * w * expected)) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("speed_hz", [37.0, 200.0, 333.3])
def test_fractional_delay_cancels_discrete_lowpass_phase(speed_hz):
    n = repetitive.delay_samples(speed_hz, 1e4, DT)
    w = 2 * math.pi * speed_hz
    total = repetitive._lowpass_response(1e4, DT, w) * repetitive._interp_delay_response(n, w, DT)
    assert np.angle(total) == pytest.approx(0.0, abs=1e-9)
    assert n != round(n)  # genuinely fractional at these speeds


def test_discrete_delay_tends_to_eq14_as_sampling_gets_fast():
    t_cont = repetitive.delay_seconds_continuous(200.0, 1e4)
    errs = [abs(repetitive.delay_samples(200.0, 1e4, dt) * dt - t_cont) for dt in (1e-4, 1e-5, 1e-6)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-9


def test_internal_model_step_matches_its_transfer_function():
    speed, wl = 200.0, 1e4
    n = repetitive.delay_samples(speed, wl, DT)
    a, b = repetitive.lowpass_coefficients(wl, DT)
    buf = np.zeros(repetitive.buffer_length(DT))
    rng = np.random.default_rng(3)
    e = rng.normal(size=600)
    got = np.empty_like(e)
    p = d = 0.0
    for k, ek in enumerate(e):
        p, d = repetitive.step(ek, buf, k % buf.size, n, p, d, a, b, 1e9)
        got[k] = p
    ref = control.forced_response(repetitive.internal_model_tf(speed, wl, DT), T=np.arange(e.size) * DT, U=e).y[0]
    np.testing.assert_allclose(got, ref, rtol=1e-8, atol=1e-10)


def test_lead_step_matches_its_transfer_function_and_continuous_shape():
    b0, b1, a1 = repetitive.lead_coefficients(3142.0, 0.1, DT)
    rng = np.random.default_rng(4)
    x = rng.normal(size=300)
    got = np.empty_like(x)
    xp = yp = 0.0
    for k, xk in enumerate(x):
        yp = repetitive.lead_step(xk, xp, yp, b0, b1, a1)
        xp = xk
        got[k] = yp
    tf = repetitive.lead_tf(3142.0, 0.1, DT)
    ref = control.forced_response(tf, T=np.arange(x.size) * DT, U=x).y[0]
    np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-12)
    # C_f(0) = 1 and, well below Nyquist, the Tustin lead matches (s+ω_w)/(k_op s+ω_w)
    w = 2 * math.pi * 400
    cont = (1j * w + 3142.0) / (0.1j * w + 3142.0)
    assert abs(tf(np.exp(1j * w * DT)) - cont) / abs(cont) < 0.01
    assert tf(1.0).real == pytest.approx(1.0, rel=1e-12)
