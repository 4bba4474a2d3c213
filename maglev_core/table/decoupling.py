"""The decoupling transforms of Hu 2009 eq. 16–22, and the decoupled linear plant of eq. 23–25.

Output (coordinate) transform, eq. 16–18, from the four corner sensors to (z, α, β):

    z = (z1 + z2 + z3 + z4)/4,   α = (z3 + z4 − z1 − z2)/(4b),   β = (z1 + z3 − z2 − z4)/(4a)

Input transform, eq. 19–22, from the three loop outputs to the four corner drives:

    u1 = u_z − u_α + u_β,  u2 = u_z − u_α − u_β,  u3 = u_z + u_α + u_β,  u4 = u_z + u_α − u_β

The controllers here work on corner-equivalent displacements (z, b·α, a·β), all in sensor
volts, so ``OUT`` below is eq. 16–18 with rows 2 and 3 multiplied by b and a. Both maps are
3×4; adding the fourth, "twist" mode w = (z1 − z2 − z3 + z4)/4 (which a rigid table cannot
have, and which u_w = 0 never excites) makes them square and mutually inverse.
"""

from __future__ import annotations

import numpy as np

from .geometry import kinematics, mass_matrix

#: eq. 16–18 in corner-equivalent units: (z, b·α, a·β) = OUT @ (z1..z4)
OUT = np.array([
    [1.0, 1.0, 1.0, 1.0],
    [-1.0, -1.0, 1.0, 1.0],
    [1.0, -1.0, 1.0, -1.0],
]) / 4.0

#: eq. 19–22: (u1..u4) = IN @ (u_z, u_α, u_β)
IN = np.array([
    [1.0, -1.0, 1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, 1.0],
    [1.0, 1.0, -1.0],
])

TWIST_OUT = np.array([1.0, -1.0, -1.0, 1.0]) / 4.0
TWIST_IN = np.array([1.0, -1.0, -1.0, 1.0])


def out_full() -> np.ndarray:
    """4×4 output transform: eq. 16–18 plus the twist row."""
    return np.vstack([OUT, TWIST_OUT])


def in_full() -> np.ndarray:
    """4×4 input transform: eq. 19–22 plus the twist column."""
    return np.column_stack([IN, TWIST_IN])


def modal_plant(a, b, mass, j_roll, j_pitch, dx, dy, payload, k_i, k_x, amp_gain):
    """Linearised plant in loop coordinates: d²y/dt² = K·y + B·u (y = (z, bα, aβ) in m, u in V).

    ``k_i``, ``k_x``: per-pair current and position stiffness, arrays of 4 (eq. 1 linearised).
    Returns (B, K), both 3×3. With identical pairs and the centre of mass at the centre both are
    diagonal: that is the decoupling of eq. 23–25. Off-diagonal terms are the residual coupling.
    """
    J = kinematics(a, b)
    S = np.diag([1.0, b, a])                      # q -> loop coordinates
    Minv = np.linalg.inv(mass_matrix(mass, j_roll, j_pitch, dx, dy, payload))
    Ki = np.diag(np.asarray(k_i, float))
    Kx = np.diag(np.asarray(k_x, float))
    Sinv = np.linalg.inv(S)
    B = S @ Minv @ J.T @ Ki @ IN * amp_gain
    K = S @ Minv @ J.T @ Kx @ J @ Sinv
    return B, K
