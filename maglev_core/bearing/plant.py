"""Rotor, amplifier and sensor of one radial axis of the Xu 2017 bearing (eq. 1-3).

One axis (X; Y is identical) of a rigid rotor carried by two identical hybrid bearings,
hence the factors 2::

    m·ẍ = 2·k_i·i + 2·k_x·x + F            (eq. 2, F = gravity + unbalance + contact)
    di/dt = ω_w·(i_cmd − i)                 (amplifier G_w(s) = k_w·ω_w/(s+ω_w), i_cmd = k_w·u)
    y = k_s·(x + x_r)                       (sensor with runout x_r, eq. 3)

State ``[x (m), v (m/s), i (A)]``, inputs ``[i_cmd (A), F (N)]``. The sampled plant is the
exact zero-order-hold discretisation (:func:`maglev_core.discretise.zoh`, scipy's formula).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ..discretise import zoh

GRAVITY_M_S2 = 9.81
#: gravity acts at 45° to both X and Y (paper, eq. 2)
GRAVITY_SHARE = math.sqrt(2.0) / 2.0


def state_space(v: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Continuous-time (A, B, C, D) of one axis; output is the true displacement x (m)."""
    m = v["mass_kg"]
    ki, kx = v["current_stiffness_N_per_A"], v["position_stiffness_N_per_m"]
    ww = v["amp_bandwidth_rad_s"]
    a = np.array([[0.0, 1.0, 0.0],
                  [2.0 * kx / m, 0.0, 2.0 * ki / m],
                  [0.0, 0.0, -ww]])
    b = np.array([[0.0, 0.0],
                  [0.0, 1.0 / m],
                  [ww, 0.0]])
    c = np.array([[1.0, 0.0, 0.0]])
    d = np.zeros((1, 2))
    return a, b, c, d


def discretize(v: Mapping[str, Any], dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact ZOH discretisation (Ad, Bd) of :func:`state_space` at sample period ``dt``."""
    a, b, _, _ = state_space(v)
    return zoh(a, b, dt)


def gravity_force_N(v: Mapping[str, Any]) -> float:
    """Gravity component along one axis, √2/2·m·g (acts in −x)."""
    return GRAVITY_SHARE * v["mass_kg"] * GRAVITY_M_S2


def dc_current_A(v: Mapping[str, Any]) -> float:
    """Coil current that carries gravity with the rotor centred: √2/2·G / (2·k_i)."""
    return gravity_force_N(v) / (2.0 * v["current_stiffness_N_per_A"])


def zero_power_offset_um(v: Mapping[str, Any]) -> float:
    """Offset at which the permanent magnets alone carry gravity: √2/2·G / (2·k_x), in µm."""
    kx = v["position_stiffness_N_per_m"]
    return math.inf if kx == 0 else 1e6 * gravity_force_N(v) / (2.0 * kx)
