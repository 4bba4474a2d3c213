"""Force of one differential electromagnet pair: Hu 2009 eq. 1, nonlinear, plus its linearisation.

Each corner carries a pair of U magnets, one above and one below the rail, both fixed to the
table. With the table's corner displacement ``z`` (up positive) the upper gap is C_0 − z and
the lower gap C_0 + z (so the paper's gap increment of the upper magnet is e = −z). The net
upward force is eq. 1,

    F = (k/4)·[(I_u + i)²/(C_0 − z)² − (I_l − i)²/(C_0 + z)²],   k = μ0·A·N²/4  (eq. 2)

generalised to the unequal bias currents of section 4 (I_u = 1.1 A, I_l = 0.9 A; eq. 1 is
the case I_u = I_l = I_0). Coil currents cannot reverse (unipolar drivers): each is clipped
at 0. Gaps are floored at ``g_min`` so the law stays finite; the stops (kernel) keep the
table away from that floor.
"""

from __future__ import annotations

import math

import numba

MU0 = 4e-7 * math.pi


def pair_constant(pole_area_cm2: float, turns: float) -> float:
    """k/4 of eq. 1 in N·m²/A², with k = μ0·A·N²/4 (eq. 2)."""
    return MU0 * pole_area_cm2 * 1e-4 * turns**2 / 16.0


@numba.njit(cache=True, nogil=True, error_model="numpy")
def pair_force(kq, bias_u, bias_l, i, z, gap, g_min):
    """Net upward force (N) of one pair, eq. 1. ``kq`` = k/4, currents A, lengths m."""
    iu = bias_u + i
    il = bias_l - i
    if iu < 0.0:
        iu = 0.0
    if il < 0.0:
        il = 0.0
    gu = gap - z
    gl = gap + z
    if gu < g_min:
        gu = g_min
    if gl < g_min:
        gl = g_min
    return kq * (iu * iu / (gu * gu) - il * il / (gl * gl))


def linear_stiffness(kq: float, bias_u: float, bias_l: float, gap: float) -> tuple[float, float]:
    """(k_i in N/A, k_x in N/m) of one pair at z = 0, i = 0: ∂F/∂i and ∂F/∂z of eq. 1."""
    k_i = 2.0 * kq * (bias_u + bias_l) / gap**2
    k_x = 2.0 * kq * (bias_u**2 + bias_l**2) / gap**3
    return k_i, k_x
