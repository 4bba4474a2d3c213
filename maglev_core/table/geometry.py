"""Rigid-table geometry and mass properties (Hu 2009 section 2.3, the symbols of eq. 16–25).

Coordinates of the table: heave z of the table centre (up), roll α about the x axis and pitch
β about the y axis, q = (z, α, β). The four magnet pairs sit at the corners

    pair:  1        2        3        4
    x:    −a       +a       −a       +a
    y:    −b       −b       +b       +b

so that, for small angles, the corner displacements are z_k = z + y_k·α − x_k·β, i.e. the
kinematic matrix J (4×3) below. This corner numbering makes eq. 16–18 exactly the inverse of
J on rigid motions, and eq. 19–22 exactly J with its columns normalised (see decoupling.py).
Corner forces act on the table through Jᵀ (force, torque about x, torque about y).

The centre of mass may sit off the table centre by (d_x, d_y); a payload is a point mass at
the centre. The mass matrix about the centre is then
M = Σ m_i·[1, y_i, −x_i]ᵀ[1, y_i, −x_i], with J_α, J_β about the centre of mass.
"""

from __future__ import annotations

import numpy as np

G = 9.81  # m/s²


def corners(a: float, b: float) -> tuple[np.ndarray, np.ndarray]:
    """(x_k, y_k) of the four pairs, m."""
    return np.array([-a, a, -a, a]), np.array([-b, -b, b, b])


def kinematics(a: float, b: float) -> np.ndarray:
    """J (4×3): corner displacements z_k = J·(z, α, β)."""
    x, y = corners(a, b)
    return np.column_stack([np.ones(4), y, -x])


def mass_matrix(mass: float, j_roll: float, j_pitch: float, dx: float, dy: float, payload: float) -> np.ndarray:
    """M (3×3) about the table centre; table CoM at (dx, dy), payload point mass at the centre."""
    return np.array([
        [mass + payload, mass * dy, -mass * dx],
        [mass * dy, j_roll + mass * dy**2, -mass * dx * dy],
        [-mass * dx, -mass * dx * dy, j_pitch + mass * dx**2],
    ])


def gravity_load(mass: float, dx: float, dy: float, payload: float) -> np.ndarray:
    """Generalised gravity force (N, N·m, N·m) on q = (z, α, β)."""
    return -G * np.array([mass + payload, mass * dy, -mass * dx])


def point_load(x: float, y: float) -> np.ndarray:
    """Generalised force per newton of a *downward* force applied at (x, y)."""
    return -np.array([1.0, y, -x])
