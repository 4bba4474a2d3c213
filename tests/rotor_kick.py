"""Test helper: the growth rate of the whole rotor's tilt after a kick, as the simulator gives it."""

from __future__ import annotations

import numpy as np

from maglev_core.rotor import Simulator
from maglev_core.rotor import kernel as K


def tilt_growth(values: dict, speed_hz: float, samples: int = 40000) -> float:
    """Growth rate (1/s) of the tilt x_B − x_A after a 1 µm tilt kick at 1 s, fitted to the
    envelope (peak-to-peak per 1000 samples) over the last three quarters of ``samples``."""
    sim = Simulator(dict(values, speed_hz=speed_hz))
    sim.advance(20000)
    sim._st[K.PX] += 1e-6
    tr = sim.advance(samples)
    tilt = tr["x_b_um"] - tr["x_a_um"]
    n = 1000
    env = np.array([np.ptp(tilt[i:i + n]) for i in range(0, len(tilt) - n + 1, n)])
    t = tr["t_s"][n // 2::n][:len(env)]
    late = slice(len(env) // 4, None)
    return float(np.polyfit(t[late], np.log(env[late]), 1)[0])
