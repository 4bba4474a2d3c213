"""Rigid rotor in two radial hybrid bearings: 4 DOF with gyroscopics (the Xu 2017 machine whole).

Generalised coordinates q = [x, y, φ_x, φ_y]: centre-of-mass displacement and the slopes
φ_x = dx/dz, φ_y = dy/dz of the spin axis (z along the shaft, spin Ω about +z, from x to y).
A point at axial position z moves by x + z·φ_x, y + z·φ_y. Equations of motion::

    m·ẍ = F_x                    J_t·φ̈_x + J_p·Ω·φ̇_y = M_x
    m·ÿ = F_y                    J_t·φ̈_y − J_p·Ω·φ̇_x = M_y

with F and M the sum of the bearing forces F_j = k_i·i_j + k_x·(displacement at z_j) and
their moments z_j·F_j, plus gravity (√2/2·m·g on x and y, at the centre of mass), static
unbalance m·ε·Ω², couple unbalance (J_t − J_p)·χ·Ω² and the CMG gimbal load. In complex form
(φ = φ_x + i·φ_y) the free conical motion obeys J_t·φ̈ − i·J_p·Ω·φ̇ + k_θ·φ = 0, whose whirl
frequencies solve J_t·ω² ∓ J_p·Ω·ω − k_θ = 0 (− forward, + backward).

Each of the four channels (A-x, A-y, B-x, B-y) has the bearing's amplifier
di/dt = ω_w·(i_cmd − i). State (12): [q, q̇, i_Ax, i_Ay, i_Bx, i_By]; inputs (8): the four
current commands and the generalised forces [F_x, F_y, M_x, M_y]. The sampled plant is the
exact ZOH discretisation (:func:`maglev_core.discretise.zoh`, scipy's formula) at the current speed.

Sensors measure at :func:`sensor_planes` (as drawn, or in the bearing planes: the paper's
assumption); the controller may first turn the two sensor planes' signals into the bearing planes'
displacements (:func:`sensor_map`, the standard remedy for non-collocation).

With a symmetric rotor, colocated sensors and equal channels, x_A = x_B = x and the
cylindrical motion is exactly ``bearing.plant`` (m·ẍ = 2·k_i·i + 2·k_x·x): the paper's model
is this model's special case.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ..bearing import plant as bearing_plant
from ..discretise import zoh

N_Q = 4
N_MECH = 8
N_STATE = 12
N_CMD = 4
N_FORCE = 4
N_INPUT = N_CMD + N_FORCE
#: channel order: (bearing, axis) with bearing 0 = A, 1 = B and axis 0 = x, 1 = y
CHANNELS = ((0, 0), (0, 1), (1, 0), (1, 1))
CHANNEL_NAMES = ("Ax", "Ay", "Bx", "By")


def positions(v: Mapping[str, Any], kind: str) -> tuple[float, float]:
    """Axial positions (z_A, z_B) of the ``bearing``, ``sensor`` or ``backup`` planes."""
    return float(v[f"{kind}_a_z_m"]), float(v[f"{kind}_b_z_m"])


def sensor_planes(v: Mapping[str, Any]) -> tuple[float, float]:
    """Where the sensors measure: the bearing planes when ``sensors_collocated`` (the paper's
    assumption), else ``sensor_a_z_m``/``sensor_b_z_m`` (as drawn: 28 mm inboard)."""
    return positions(v, "bearing") if bool(v.get("sensors_collocated", False)) else positions(v, "sensor")


def controller_planes(v: Mapping[str, Any]) -> tuple[float, float]:
    """The planes the per-channel controller blocks see: the bearing planes when the sensor
    signals are transformed to them (``sensor_transform``), else the sensor planes."""
    return positions(v, "bearing") if bool(v.get("sensor_transform", False)) else sensor_planes(v)


def sensor_map_2x2(v: Mapping[str, Any]) -> np.ndarray:
    """M (2×2) with [s'_A, s'_B] = M·[s_A, s_B] per axis: the two sensor signals (at z_sA, z_sB)
    turned into the displacement at the controller planes z'_A, z'_B (:func:`controller_planes`).
    The rigid axis through the two sensor readings, d(z) = s_A·(z_sB − z)/(z_sB − z_sA) +
    s_B·(z − z_sA)/(z_sB − z_sA), evaluated at z'; the identity when the planes coincide."""
    sa, sb = sensor_planes(v)
    ca, cb = controller_planes(v)
    if (ca, cb) == (sa, sb):
        return np.eye(2)
    d = sb - sa
    return np.array([[(sb - ca) / d, (ca - sa) / d], [(sb - cb) / d, (cb - sa) / d]])


def sensor_map(v: Mapping[str, Any]) -> np.ndarray:
    """:func:`sensor_map_2x2` for both axes in channel order (4×4 over [A-x, A-y, B-x, B-y])."""
    m2 = sensor_map_2x2(v)
    out = np.zeros((4, 4))
    for r, (jr, ar) in enumerate(CHANNELS):
        for c, (jc, ac) in enumerate(CHANNELS):
            if ar == ac:
                out[r, c] = m2[jr, jc]
    return out


def plane_matrix(z: tuple[float, float]) -> np.ndarray:
    """T (4×4): displacements [x_A, y_A, x_B, y_B] (channel order) = T·q at the planes ``z``."""
    t = np.zeros((4, N_Q))
    for c, (j, axis) in enumerate(CHANNELS):
        t[c, axis] = 1.0
        t[c, 2 + axis] = z[j]
    return t


def mass_matrix(v: Mapping[str, Any]) -> np.ndarray:
    m, jt = v["mass_kg"], v["transverse_inertia_kg_m2"]
    return np.diag([m, m, jt, jt])


def gyroscopic_matrix(v: Mapping[str, Any]) -> np.ndarray:
    """G with M·q̈ + Ω·G·q̇ = …: J_p couples the tilt rates (skew-symmetric)."""
    g = np.zeros((N_Q, N_Q))
    g[2, 3] = v["polar_inertia_kg_m2"]
    g[3, 2] = -v["polar_inertia_kg_m2"]
    return g


def state_space(v: Mapping[str, Any], speed_hz: float | None = None):
    """Continuous (A, B): state [q, q̇, i] (12), input [i_cmd (4), F_x, F_y, M_x, M_y]."""
    w = 2.0 * math.pi * (v["speed_hz"] if speed_hz is None else speed_hz)
    ki, kx = v["current_stiffness_N_per_A"], v["position_stiffness_N_per_m"]
    ww = v["amp_bandwidth_rad_s"]
    minv = np.linalg.inv(mass_matrix(v))
    tb = plane_matrix(positions(v, "bearing"))
    a = np.zeros((N_STATE, N_STATE))
    a[0:4, 4:8] = np.eye(4)
    a[4:8, 0:4] = minv @ (kx * tb.T @ tb)            # negative stiffness of the magnets
    a[4:8, 4:8] = -w * minv @ gyroscopic_matrix(v)
    a[4:8, 8:12] = minv @ (ki * tb.T)
    a[8:12, 8:12] = -ww * np.eye(4)
    b = np.zeros((N_STATE, N_INPUT))
    b[8:12, 0:4] = ww * np.eye(4)
    b[4:8, 4:8] = minv
    return a, b


def discretize(v: Mapping[str, Any], dt: float, speed_hz: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH (Ad, Bd) of :func:`state_space` at sample period ``dt``."""
    a, b = state_space(v, speed_hz)
    return zoh(a, b, dt)


def gravity_force_N(v: Mapping[str, Any]) -> float:
    """Gravity on each of x and y, √2/2·m·g (−x, −y), as the paper's eq. 2."""
    return bearing_plant.gravity_force_N(v)


def dc_currents_A(v: Mapping[str, Any]) -> np.ndarray:
    """Channel currents carrying gravity with the rotor centred (each bearing its lever share)."""
    za, zb = positions(v, "bearing")
    fg = gravity_force_N(v)
    ki = v["current_stiffness_N_per_A"]
    share_a, share_b = zb / (zb - za), -za / (zb - za)   # statics: F_A + F_B = G, z_A·F_A + z_B·F_B = 0
    return np.array([share_a, share_a, share_b, share_b]) * fg / ki


def gimbal_moment_Nm(v: Mapping[str, Any], speed_hz: float | None = None) -> float:
    """J_p·Ω·ω_g: the gyroscopic moment of the gimbal rate (gimbal axis along x), in the x–z plane."""
    w = 2.0 * math.pi * (v["speed_hz"] if speed_hz is None else speed_hz)
    return v["polar_inertia_kg_m2"] * w * math.radians(v["gimbal_rate_deg_s"])


def gimbal_bearing_load_N(v: Mapping[str, Any]) -> float:
    """Force each bearing must add to react the gimbal moment: J_p·Ω·ω_g / (z_B − z_A)."""
    za, zb = positions(v, "bearing")
    return gimbal_moment_Nm(v) / (zb - za)


def equivalent_stiffness(v: Mapping[str, Any], speed_hz: float | None = None) -> tuple[float, float]:
    """Per-bearing (k, c) of the PID loop at low frequency (N/m, N·s/m):
    c = k_i·k_w·k_s·k_D (N·s/m), k = k_i·k_w·k_s·k_p − k_x: the textbook reduction used by the
    closed-form tests."""
    gain = v["current_stiffness_N_per_A"] * v["amp_gain_A_per_V"] * v["sensor_gain_V_per_m"]
    return gain * v["kp"] - v["position_stiffness_N_per_m"], gain * v["kd"]


def rigid_frequencies_hz(m: float, jt: float, jp: float, k_a: float, k_b: float, za: float, zb: float,
                         speed_hz: float) -> dict[str, float]:
    """Closed-form rigid-rotor frequencies on two springs (symmetric case: z_A = −z_B = l):
    cylindrical √(2k/m); conical forward/backward from J_t·ω² ∓ J_p·Ω·ω − k_θ = 0, k_θ = 2k·l²."""
    if abs(za + zb) > 1e-12 or k_a != k_b:
        raise ValueError("closed form only for a symmetric rotor")
    k, l = k_a, zb
    w = 2.0 * math.pi * speed_hz
    kt = 2.0 * k * l * l
    disc = math.sqrt((jp * w) ** 2 + 4.0 * jt * kt)
    return {
        "cylindrical_hz": math.sqrt(2.0 * k / m) / (2.0 * math.pi),
        "conical_forward_hz": (jp * w + disc) / (2.0 * jt) / (2.0 * math.pi),
        "conical_backward_hz": (-jp * w + disc) / (2.0 * jt) / (2.0 * math.pi),
    }
