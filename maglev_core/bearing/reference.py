"""The PID-only sampled loop of one axis as a python-control system (an independent reference).

Built from python-control pieces only (ZOH plant via ``control.sample_system``, the PID's
discrete transfer function, a sensor gain) and joined with ``control.interconnect``. Inputs
are the runout x_r (m) and the external force F (N); outputs are x (m) and coil current
i (A). Linear: no amplifier limit, no contact. The tests compare the numba kernel with
``control.forced_response`` of this system; ``benchmarks/bench_sim.py`` times both.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import control
import numpy as np

from . import pid, plant


def pid_loop(v: Mapping[str, Any]) -> control.StateSpace:
    dt = 1.0 / v["sample_rate_hz"]
    plant_d = control.sample_system(control.ss(*plant.state_space(v)), dt, method="zoh")
    plant_d = control.ss(plant_d.A, plant_d.B, [[1, 0, 0], [0, 0, 1]], np.zeros((2, 2)), dt,
                         inputs=["icmd", "F"], outputs=["x", "i"])
    ctrl = control.tf2ss(v["amp_gain_A_per_V"] * pid.transfer_function(
        v["kp"], v["ki"], v["kd"], v["kd_filter_hz"], dt))
    ctrl = control.ss(ctrl.A, ctrl.B, ctrl.C, ctrl.D, dt, inputs=["e"], outputs=["icmd"])
    ks = v["sensor_gain_V_per_m"]
    sensor = control.ss(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), [[-ks, -ks]], dt,
                        inputs=["x", "xr"], outputs=["e"])
    return control.interconnect([plant_d, ctrl, sensor], inplist=["xr", "F"], outlist=["x", "i"])


def pid_loop_inputs(v: Mapping[str, Any], n: int) -> np.ndarray:
    """Inputs [x_r, F] over n samples for the X axis, as the kernel forms them
    (1× runout only, unbalance force at mid-step, gravity)."""
    dt = 1.0 / v["sample_rate_hz"]
    w = 2 * math.pi * v["speed_hz"]
    theta = w * dt * np.arange(n)
    xr = 1e-6 * v["runout1_um"] * np.sin(theta + math.radians(v["runout1_phase_deg"]))
    f_unb = v["mass_kg"] * 1e-6 * v["unbalance_um"] * w * w
    force = f_unb * np.cos(theta + 0.5 * w * dt + math.radians(v["unbalance_phase_deg"])) - plant.gravity_force_N(v)
    return np.vstack([xr, force])
