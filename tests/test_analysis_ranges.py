"""Stable ranges against independent computations: Routh–Hurwitz, eigenvalues vs argument principle."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from maglev_core.analysis.bearing import frequency, loops, ranges, root_locus, speed_sweep
from maglev_core.bearing import repetitive


def routh_stable(coeffs) -> bool:
    """Routh–Hurwitz: all roots of the polynomial (highest power first) in the open LHP."""
    c = np.asarray(coeffs, dtype=float)
    c = c / c[0]
    n = len(c)
    rows = [c[0::2].copy(), c[1::2].copy()]
    width = len(rows[0])
    rows = [np.pad(r, (0, width - len(r))) for r in rows]
    for _ in range(n - 2):
        a, b = rows[-2], rows[-1]
        if b[0] == 0:
            return False
        new = np.zeros(width)
        for j in range(width - 1):
            new[j] = (b[0] * a[j + 1] - a[0] * b[j + 1]) / b[0]
        rows.append(new)
    first = np.array([r[0] for r in rows[:n]])
    return bool(np.all(first > 0))


def paper_characteristic(v, kg):
    """s²(s+ω_w)(ms²−2k_x) + k_wω_w(k_D s²+k_p s+k_I)(2k_ik_s s − k_g(ms²−2k_x)) — the
    continuous loop of Fig. 3 with the ideal PID, written out by hand (no python-control)."""
    m, ki, kx = v["mass_kg"], v["current_stiffness_N_per_A"], v["position_stiffness_N_per_m"]
    ks, kw, ww = v["sensor_gain_V_per_m"], v["amp_gain_A_per_V"], v["amp_bandwidth_rad_s"]
    rotor = np.array([m, 0.0, -2 * kx])
    lhs = np.polymul([1.0, 0.0, 0.0], np.polymul([1.0, ww], rotor))
    pid = kw * ww * np.array([v["kd"], v["kp"], v["ki"]])
    fb = np.polysub([2 * ki * ks, 0.0], kg * rotor)
    return np.polyadd(lhs, np.polymul(pid, fb))


def test_kg_continuous_reproduces_934(xu2017):
    lo, hi = ranges.kg_range(xu2017, "continuous")
    assert abs(lo) < 1e-3                      # k_g = 0 is the boundary (C_g's pole at s = 0)
    assert hi == pytest.approx(934.0, rel=0.02)


def test_kg_limit_agrees_with_routh_hurwitz(xu2017):
    hi = ranges.kg_range(xu2017, "continuous")[1]
    assert routh_stable(paper_characteristic(xu2017, 0.99 * hi))
    assert not routh_stable(paper_characteristic(xu2017, 1.01 * hi))
    assert routh_stable(paper_characteristic(xu2017, 1.0))
    assert not routh_stable(paper_characteristic(xu2017, -1.0))
    routh_hi = brentq(lambda k: 0.5 - routh_stable(paper_characteristic(xu2017, k)), 500, 2000, xtol=1e-6)
    assert routh_hi == pytest.approx(hi, rel=1e-5)


def test_filter_sampling_and_delay_move_the_kg_limit_as_expected(xu2017):
    cont = ranges.kg_range(xu2017, "continuous")[1]
    filt = ranges.kg_range(xu2017, "continuous_filtered")[1]
    samp = ranges.kg_range(xu2017, "sampled")[1]
    dly = ranges.kg_range(xu2017, "sampled_delay")[1]
    assert abs(filt / cont - 1) < 0.01         # the 5 kHz derivative filter hardly matters
    assert dly < samp < cont                   # sampling, then a sample of delay, cost stability
    slow = ranges.kg_range({**xu2017, "sample_rate_hz": 5000.0}, "sampled")[1]
    assert slow < samp


def test_root_locus_crosses_where_the_range_ends(xu2017):
    hi = ranges.kg_range(xu2017, "continuous")[1]
    loc = root_locus.kg_root_locus(xu2017, gains=np.array([0.5 * hi, 0.999 * hi, 1.001 * hi]))
    re = np.asarray(loc["poles_real"]).max(axis=1)
    assert re[0] < 0 and re[1] < 0 < re[2]
    assert loc["unstable_from_kg"] == pytest.approx(1.001 * hi)


def test_internal_model_state_space_matches_its_transfer_function():
    dt = 1 / 20000
    ss = repetitive.internal_model_ss(200.0, 1e4, dt)
    tf = repetitive.internal_model_tf(200.0, 1e4, dt)
    z = np.exp(1j * np.linspace(1.0, math.pi / dt, 40) * dt)
    a = np.array([complex(np.squeeze(ss(zz))) for zz in z])
    b = np.array([complex(np.squeeze(tf(zz))) for zz in z])
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("delay", [0, 1])
def test_krc_sampled_eigenvalues_agree_with_argument_principle(xu2017, delay):
    eig = ranges.krc_range(xu2017, "sampled_delay" if delay else "sampled")
    comp = frequency.sampled(xu2017, frequency.dense_grid(xu2017, True), delay=delay)
    arg = ranges.krc_range_frequency(comp, frozenset({"cg", "rc"}), xu2017["krc"])
    assert eig[0] < 0 < xu2017["krc"] < eig[1]
    assert arg[1] == pytest.approx(eig[1], rel=0.01)
    assert arg[0] == pytest.approx(eig[0], rel=0.05)


def test_krc_continuous_close_to_sampled(xu2017):
    cont = ranges.krc_range(xu2017, "continuous")
    samp = ranges.krc_range(xu2017, "sampled")
    assert cont[1] == pytest.approx(samp[1], rel=0.03)


def test_speed_sweep_agrees_with_eigenvalues(xu2017):
    res = speed_sweep.sweep(xu2017, speeds_hz=np.arange(40.0, 241.0, 20.0))
    for speed, flag in zip(res["speeds_hz"], res["stable"]):
        if speed in (40.0, 100.0, 200.0):
            eig = loops.stability_abscissa(loops.sampled_loop(xu2017, frozenset({"cg", "rc"}), speed_hz=speed))
            assert flag == (eig < 0), speed
    assert any(lo <= 200.0 <= hi for lo, hi in res["bands_hz"])
