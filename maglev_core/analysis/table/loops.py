"""Linear loops of the Hu 2009 table, per axis: plant, PID (continuous and as the kernel samples it),
closed-loop poles and the stable K_p–K_d map.

Built on the table model (``maglev_core.table``): the decoupled plant of eq. 23–25 in loop
coordinates (z, b·α, a·β) from ``decoupling.modal_plant`` with the pair stiffnesses of
``force_law.linear_stiffness`` (eq. 1 linearised), the first-order current amplifier, the
sensor gain. Per axis, in sensor volts::

    P(s) = k_s·B_jj / ((s² − K_jj)·(τ_a·s + 1))           (current-driven plant, amplifier lag)
    C(s) = K_p + K_i/s + K_d·s/(τ_d·s + 1)                (base gains; set-point weights of
                                                           ``pid_form`` do not move poles)

The sampled loop is the ZOH of P at ``sample_rate_hz`` with the PID as ``table/kernel.py``
runs it: backward-difference filtered derivative, and the integrator updated *after* the
output, so it enters as K_i·h/(z − 1). (The kernel integrates the mechanics with substeps of
semi-implicit Euler; the ZOH here is the exact limit of that.) The fuzzy tuner changes the
gains around the base values every sample; it is nonlinear and not part of this analysis —
the step/push figures compare it with fixed PID in simulation.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import control
import numpy as np

from ...table.decoupling import modal_plant
from ...table.force_law import linear_stiffness
from ...table.chain import pair_constants

AXES = ("z", "roll", "pitch")


def axis_plant(v: Mapping[str, Any], j: int) -> control.TransferFunction:
    """Continuous P_j(s): loop output (V) → sensor volts of axis ``j`` (0 z, 1 roll, 2 pitch)."""
    kq = pair_constants(v)
    ki, kx = zip(*(linear_stiffness(k, v["bias_upper_A"], v["bias_lower_A"], v["gap_mm"] * 1e-3) for k in kq))
    b, k = modal_plant(v["a_mm"] * 1e-3, v["b_mm"] * 1e-3, v["mass_kg"], v["J_roll_kg_m2"], v["J_pitch_kg_m2"],
                       v["com_x_mm"] * 1e-3, v["com_y_mm"] * 1e-3, v["payload_kg"], np.array(ki), np.array(kx),
                       v["amp_gain_A_per_V"])
    ks = v["sensor_gain_V_per_mm"] * 1e3
    tau = 1.0 / (2 * math.pi * v["amp_bandwidth_hz"])
    return control.tf([ks * b[j, j]], np.polymul([1.0, 0.0, -k[j, j]], [tau, 1.0]))


def pid_continuous(kp, ki, kd, v) -> control.TransferFunction:
    s = control.tf("s")
    tau = 1.0 / (2 * math.pi * v["kd_filter_hz"])
    return kp + ki / s + kd * s / (tau * s + 1)


def pid_sampled_parts(v, dt) -> tuple[control.TransferFunction, control.TransferFunction, control.TransferFunction]:
    """Unit-gain P, I, D parts of the kernel's discrete PID (sum = C(z) for K = 1 each)."""
    tau = 1.0 / (2 * math.pi * v["kd_filter_hz"])
    alpha = tau / (tau + dt)
    z = control.tf([1.0, 0.0], [1.0], dt)
    return (control.tf([1.0], [1.0], dt), dt / (z - 1), (1.0 / (tau + dt)) * (z - 1) / (z - alpha))


def gains(v, axis: str) -> tuple[float, float, float]:
    return v[f"kp_{axis}"], v[f"ki_{axis}"], v[f"kd_{axis}"]


def char_parts(v, j, dt):
    """Polynomials (den_P·den_C, num_P·P-part, num_P·I-part, num_P·D-part) over the common
    denominator (z − 1)(z − α): χ(z) = D0 + K_p·Np + K_i·Ni + K_d·Nd."""
    pd = control.sample_system(axis_plant(v, j), dt, method="zoh")
    num_p, den_p = np.ravel(pd.num[0][0]), np.ravel(pd.den[0][0])
    tau = 1.0 / (2 * math.pi * v["kd_filter_hz"])
    alpha = tau / (tau + dt)
    common = np.polymul([1.0, -1.0], [1.0, -alpha])
    p_part = common
    i_part = dt * np.array([1.0, -alpha])
    d_part = (1.0 / (tau + dt)) * np.polymul([1.0, -1.0], [1.0, -1.0])
    return (np.polymul(den_p, common), np.polymul(num_p, p_part), np.polymul(num_p, i_part),
            np.polymul(num_p, d_part))


def poly_add(*ps):
    n = max(len(p) for p in ps)
    return sum(np.pad(p, (n - len(p), 0)) for p in ps)


def sampled_poles(v, j, kp, ki, kd) -> np.ndarray:
    d0, np_, ni, nd = char_parts(v, j, 1.0 / v["sample_rate_hz"])
    return np.roots(poly_add(d0, kp * np_, ki * ni, kd * nd))


def stable_map(v, j, n: int = 41, kp_max: float | None = None, kd_max: float | None = None) -> dict:
    """Stability of the sampled axis loop on a K_p × K_d grid (K_i at its base value)."""
    kp0, ki0, kd0 = gains(v, AXES[j])
    kp_max = 4.0 * kp0 if kp_max is None else kp_max
    kd_max = 4.0 * kd0 if kd_max is None else kd_max
    kps = np.linspace(0.0, kp_max, n)
    kds = np.linspace(0.0, kd_max, n)
    d0, np_, ni, nd = char_parts(v, j, 1.0 / v["sample_rate_hz"])
    grid = np.zeros((n, n), dtype=bool)
    for a, kp in enumerate(kps):
        for b, kd in enumerate(kds):
            grid[a, b] = np.max(np.abs(np.roots(poly_add(d0, kp * np_, ki0 * ni, kd * nd)))) < 1.0
    return {"kp": kps.tolist(), "kd": kds.tolist(), "ki": ki0, "stable": grid.tolist(),
            "stable_fraction": float(grid.mean())}
