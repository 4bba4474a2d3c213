"""The notch block (bearing/notch.py, declared in bearing/chain.py): its sampled law against
python-control's Tustin of the same continuous notch, its continuous law against the textbook
width/depth, and the block in the kernel and in the linear analysis (issue 9)."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from maglev_core.analysis import kg_root_locus
from maglev_core.analysis.bearing.verdict import linear_verdict
from maglev_core.analysis.bearing import frequency, loops, margins
from maglev_core.bearing import Simulator, chain, notch


@pytest.fixture
def v(xu2017):
    return {**xu2017, "enable_notch": True, "notch_track_order": 0.0, "notch_hz": 320.0,
            "notch_width_hz": 60.0, "notch_depth_db": 25.0}


def test_sampled_notch_is_python_controls_prewarped_tustin(v):
    dt = 1.0 / v["sample_rate_hz"]
    w0 = 2 * math.pi * notch.centre_hz(v, dt)
    ref = control.sample_system(notch.continuous_tf(v), dt, method="tustin", prewarp_frequency=w0)
    ours = notch.sampled_tf(v, dt)
    a0 = ref.den[0][0][0]
    np.testing.assert_allclose(np.ravel(ours.num[0][0]), np.ravel(ref.num[0][0]) / a0, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(np.ravel(ours.den[0][0]), np.ravel(ref.den[0][0]) / a0, rtol=1e-10, atol=1e-12)
    # the step the kernel runs is that transfer function, sample by sample
    b0, b1, b2, a1, a2, _ = notch.coefficients(v, dt)
    rng = np.random.default_rng(1)
    x = rng.standard_normal(400)
    y = np.empty_like(x)
    s1 = s2 = 0.0
    for k, xk in enumerate(x):
        y[k], s1, s2 = notch.step.py_func(xk, s1, s2, b0, b1, b2, a1, a2)
    t = np.arange(x.size) * dt
    np.testing.assert_allclose(y, control.forced_response(ref, T=t, U=x).outputs, rtol=1e-9, atol=1e-9)
    # prewarping: the sampled notch has exactly the set depth at exactly the centre
    assert abs(abs(ours(np.exp(1j * w0 * dt))) - 10 ** (-25 / 20)) < 1e-9


def test_continuous_notch_depth_and_width(v):
    deep = {**v, "notch_depth_db": 80.0}
    n = notch.continuous_tf(deep)
    w0 = 2 * math.pi * 320.0
    zeta = 60.0 / (2 * 320.0)
    assert abs(abs(n(1j * w0)) - 1e-4) < 1e-12
    assert abs(abs(n(1e-3j)) - 1.0) < 1e-9 and abs(abs(n(1e9j)) - 1.0) < 1e-6
    for edge in (math.sqrt(1 + zeta**2) - zeta, math.sqrt(1 + zeta**2) + zeta):   # −3 dB edges, width B
        assert abs(abs(n(1j * w0 * edge)) ** 2 - 0.5) < 1e-3


def test_centre_tracks_the_speed_and_stays_below_nyquist(v):
    tracking = {**v, "notch_track_order": 2.0, "speed_hz": 150.0}
    assert notch.centre_hz(tracking) == 300.0
    assert notch.centre_hz({**v, "notch_hz": 5000.0, "sample_rate_hz": 2000.0}, 1 / 2000.0) == 0.45 * 2000.0
    sim = Simulator(tracking)
    b0 = sim._co[chain.LAYOUT.coef("notch", "b0")]
    sim.set("speed_hz", 120.0)
    sim.advance(1)
    assert sim._co[chain.LAYOUT.coef("notch", "b0")] != b0
    np.testing.assert_allclose(sim._co[chain.LAYOUT.coef("notch", "b0")],
                               notch.coefficients({**tracking, "speed_hz": 120.0}, sim.dt_s)[0], rtol=1e-15)


def test_kernel_notch_removes_its_frequency_from_the_controller_output(xu2017):
    """Notch at 1× speed: the 200 Hz content of u (runout and unbalance) drops by about the set depth."""
    base = {**xu2017, "enable_cg": False, "enable_rc": False, "notch_track_order": 1.0,
            "notch_width_hz": 40.0, "notch_depth_db": 20.0}

    def amp_1x(on: bool) -> float:
        sim = Simulator({**base, "enable_notch": on, "warmup_s": 0.3})
        tr = sim.advance(4000)                              # 0.2 s: 40 periods
        u = tr["ux_V"][-2000:] - np.mean(tr["ux_V"][-2000:])
        t = tr["t_s"][-2000:]
        return abs(np.mean(u * np.exp(-2j * np.pi * xu2017["speed_hz"] * t))) * 2

    off, on = amp_1x(False), amp_1x(True)
    assert on < 0.5 * off, (off, on)


def test_switching_the_notch_is_bumpless(xu2017):
    sim = Simulator({**xu2017, "enable_cg": False, "enable_rc": False, "notch_track_order": 1.0,
                     "notch_depth_db": 30.0})
    before = sim.advance(400)["ux_V"]
    steady = np.max(np.abs(np.diff(before)))
    for value in (True, False):
        sim.set("enable_notch", value)
        u = np.concatenate([before[-1:], sim.advance(800)["ux_V"]])
        assert np.max(np.abs(np.diff(u))) < 1.5 * steady, value
        before = u


def test_analysis_folds_the_notch_into_both_loop_models(v):
    """The state-space fold (loops) and the frequency fold (frequency) agree with the notch on."""
    enabled = frozenset({"cg", "notch"})
    dt = 1.0 / v["sample_rate_hz"]
    w = np.array([2 * math.pi * f for f in (20.0, 150.0, 320.0, 900.0)])
    z = np.exp(1j * w * dt)
    k = loops.controller_sampled(v, dt, enabled)
    p = loops.plant_sampled(v, dt)
    l_ss = np.array([-(k(zz) @ p(zz)).item() for zz in z])
    comp = frequency.sampled(v, w)
    np.testing.assert_allclose(l_ss, comp.loop(enabled, v["krc"]), rtol=1e-9)
    cont = loops.controller_continuous(v, enabled)
    l_c = np.array([-(cont(1j * ww) @ loops.plant_continuous(v)(1j * ww)).item() for ww in w])
    np.testing.assert_allclose(l_c, frequency.continuous(v, w).loop(enabled, v["krc"]), rtol=1e-9)


def test_verdict_margins_and_locus_see_the_notch(v):
    off = {**v, "enable_notch": False}
    assert margins.margins(v)["loop"] == "PID + C_g + RC + notch sampled, 0-sample delay"
    assert margins.margins(v)["phase_deg"] != margins.margins(off)["phase_deg"]
    assert linear_verdict(v)["sensitivity_peak_db"] != linear_verdict(off)["sensitivity_peak_db"]
    a, b = kg_root_locus(v, gains=np.array([500.0])), kg_root_locus(off, gains=np.array([500.0]))
    assert len(a["current_poles"]) == len(b["current_poles"]) + 2       # the notch's two poles
