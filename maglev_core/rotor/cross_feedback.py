"""Gyroscopic cross-feedback, the standard fix for the conical modes of a fast flywheel.

The spinning wheel couples the two tilt planes with J_p·Ω·φ̇ (``model``). A controller that
adds the moments

    M_x += Ω·(c_v·J_p·φ̇_y + k_d·φ_y)        M_y −= Ω·(c_v·J_p·φ̇_x + k_d·φ_x)

cancels that coupling for c_v = 1, k_d = 0 (below the amplifier bandwidth): the conical
modes keep their non-spinning frequencies and damping at every speed. The tilts are taken
from the signals the controller blocks see (the sensors', or their map to the bearing planes),
φ = (s_B − s_A)/(k_s·(z_sB − z_sA)), the rate by the PID's filtered
backward difference, and a moment M becomes the differential command ±M/(k_i·k_w·(z_B − z_A))
on the B/A channels of that plane. ``step`` returns the x- and y-plane differential voltages
per unit speed (rad/s); the kernel multiplies by Ω.
"""

from __future__ import annotations

from typing import Any, Mapping

from numba import njit

from . import model


def gains(v: Mapping[str, Any]) -> tuple[float, float]:
    """(k_v, k_d): volts of differential command per (rad/s of speed × V/s, resp. V) of tilt signal."""
    za, zb = model.positions(v, "bearing")
    sa, sb = model.controller_planes(v)   # the planes of the signals the controller blocks see
    scale = 1.0 / (v["current_stiffness_N_per_A"] * v["amp_gain_A_per_V"] * (zb - za)
                   * v["sensor_gain_V_per_m"] * (sb - sa))
    return (v["cross_velocity_gain"] * v["polar_inertia_kg_m2"] * scale,
            v["cross_disp_gain_Nm_s_per_rad"] * scale)


@njit(cache=True, nogil=True)
def step(dsx, dsy, dsx_prev, dsy_prev, rate_x, rate_y, alpha, inv_dt, kv, kd):
    """One sample. ``dsx``/``dsy``: s_B − s_A (V) per plane. Returns (δu_x, δu_y, rate_x, rate_y)."""
    rate_x = alpha * rate_x + (1.0 - alpha) * inv_dt * (dsx - dsx_prev)
    rate_y = alpha * rate_y + (1.0 - alpha) * inv_dt * (dsy - dsy_prev)
    return kv * rate_y + kd * dsy, -(kv * rate_x + kd * dsx), rate_x, rate_y
