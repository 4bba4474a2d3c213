"""Hu 2009 table: force law (eq. 1) against hand values, and the eq. 16–22 transforms."""

import math

import numpy as np
import pytest

from maglev_core.table.decoupling import IN, OUT, in_full, modal_plant, out_full
from maglev_core.table.force_law import MU0, linear_stiffness, pair_constant, pair_force
from maglev_core.table.geometry import kinematics

KQ = pair_constant(20.0, 400.0)   # k/4 with A = 20 cm², N = 400


def eq1(k, i0, i, c0, e):
    """Eq. 1 exactly as printed (equal biases I_0, gap increment e of the upper magnet)."""
    return k / 4 * ((i0 + i) ** 2 / (c0 + e) ** 2 - (i0 - i) ** 2 / (c0 - e) ** 2)


def test_pair_constant_is_mu0_A_N2_over_16():
    assert KQ == pytest.approx(4e-7 * math.pi * 20e-4 * 400**2 / 16, rel=1e-15)
    assert KQ == pytest.approx(2.5133e-5, rel=1e-4)


def test_force_at_bias_by_hand():
    # (k/4)(1.1² − 0.9²)/(2 mm)² = 2.5133e-5 · 0.40 / 4e-6 = 2.5133 N per pair
    assert pair_force(KQ, 1.1, 0.9, 0.0, 0.0, 2e-3, 1e-5) == pytest.approx(2.51327, rel=1e-5)


def test_force_off_centre_by_hand():
    # i = 0.1 A, z = +0.1 mm: 2.5133e-5·(1.2²/1.9e-3² − 0.8²/2.1e-3²) = 2.5133e-5·(398892.0 − 145124.7) = 6.3779 N
    assert pair_force(KQ, 1.1, 0.9, 0.1, 1e-4, 2e-3, 1e-5) == pytest.approx(6.3779, rel=1e-4)


@pytest.mark.parametrize("i,z", [(0.0, 0.0), (0.2, 0.0), (-0.3, 3e-4), (0.1, -8e-4)])
def test_force_equals_eq1_literally_for_equal_biases(i, z):
    k = MU0 * 20e-4 * 400**2 / 4
    assert pair_force(KQ, 1.0, 1.0, i, z, 2e-3, 1e-5) == pytest.approx(eq1(k, 1.0, i, 2e-3, -z), rel=1e-12)


def test_lumped_stiffness_matches_section_4():
    k_i, k_x = linear_stiffness(KQ, 1.1, 0.9, 2e-3)
    assert 4 * k_i == pytest.approx(100.53, rel=1e-4)      # paper: 100.53 N/A
    assert 4 * k_x == pytest.approx(50768, rel=1e-4)       # paper: 50 768 N/m


def test_linearisation_is_the_derivative_of_the_nonlinear_law():
    k_i, k_x = linear_stiffness(KQ, 1.1, 0.9, 2e-3)
    h = 1e-7
    f = lambda i, z: pair_force.py_func(KQ, 1.1, 0.9, i, z, 2e-3, 1e-5)  # noqa: E731
    assert (f(h, 0) - f(-h, 0)) / (2 * h) == pytest.approx(k_i, rel=1e-6)
    assert (f(0, h) - f(0, -h)) / (2 * h) == pytest.approx(k_x, rel=1e-6)
    # and it is nonlinear: at 0.5 mm the secant stiffness is well above k_x
    assert (f(0, 5e-4) - f(0, 0)) / 5e-4 > 1.15 * k_x        # 1.22 by hand


def test_force_stays_finite_at_and_beyond_the_rail():
    for z in (2e-3, -2e-3, 5e-3):
        assert math.isfinite(pair_force(KQ, 1.1, 0.9, 3.0, z, 2e-3, 1e-4))
    # coil currents never reverse: a huge negative i leaves only the lower coil pulling
    assert pair_force(KQ, 1.1, 0.9, -5.0, 0.0, 2e-3, 1e-5) == pytest.approx(-KQ * 5.9**2 / 4e-6)


def test_transforms_are_mutually_inverse():
    assert np.allclose(OUT @ IN, np.eye(3), atol=1e-15)
    assert np.allclose(out_full() @ in_full(), np.eye(4), atol=1e-15)
    assert np.allclose(in_full() @ out_full(), np.eye(4), atol=1e-15)


def test_eq16_18_recover_a_rigid_motion():
    a, b = 0.05, 0.04
    q = np.array([1e-4, 2e-3, -3e-3])
    zk = kinematics(a, b) @ q
    z1, z2, z3, z4 = zk
    assert (z1 + z2 + z3 + z4) / 4 == pytest.approx(q[0])             # eq. 16
    assert (z3 + z4 - z1 - z2) / (4 * b) == pytest.approx(q[1])       # eq. 17
    assert (z1 + z3 - z2 - z4) / (4 * a) == pytest.approx(q[2])       # eq. 18
    assert np.allclose(OUT @ zk, [q[0], b * q[1], a * q[2]])


def _plant(k_i_scale=(1, 1, 1, 1), dx=0.0, dy=0.0):
    k_i, k_x = linear_stiffness(KQ, 1.1, 0.9, 2e-3)
    s = np.asarray(k_i_scale, float)
    return modal_plant(0.05, 0.04, 1.24, 1.033e-3, 1.488e-3, dx, dy, 0.0, k_i * s, k_x * s, 0.344)


def test_decoupled_plant_is_diagonal_for_identical_pairs():
    B, K = _plant()
    for M in (B, K):
        off = M - np.diag(np.diag(M))
        assert np.max(np.abs(off)) < 1e-9 * np.max(np.abs(M))
    # eq. 23: heave input gain 4·(k_i/4)·k_a/m, stiffness k_x/m
    assert B[0, 0] == pytest.approx(100.53 * 0.344 / 1.24, rel=1e-4)
    assert K[0, 0] == pytest.approx(50768 / 1.24, rel=1e-4)


def test_mismatch_and_com_offset_break_the_decoupling():
    for B, K in (_plant((0.8, 1, 1, 1)), _plant(dx=0.01, dy=-0.005)):
        off = B - np.diag(np.diag(B))
        assert np.max(np.abs(off)) > 1e-3 * np.max(np.abs(B))
