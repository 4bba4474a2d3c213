"""Power model of the Xu 2017 bearing (the paper gives none; this one a reader can check).

The supply (``bus_voltage_V``, 28 V in the paper) feeds the whole magnetic-bearing
electronics. Its power is modelled as

    P(t) = base_power_W + R · Σ_channels i_c(t)²

with four coil channels (two bearings × X/Y; the two bearings carry the same current in
this model, so Σ = 2·(i_x² + i_y²)) and R = ``coil_resistance_ohm`` the effective
resistance of one channel (copper plus H-bridge conduction). Supply current is P / V_bus.

Calibration to the paper's 0.49 A → 0.24 A at 28 V (13.7 W → 6.7 W): R is set so that
the simulated change in Σ⟨i²⟩ between the PID-only and the low-power steady state accounts
for the 7 W, and base_power_W so that the low-power state draws 0.24 A. How: docs/models.md
(`python benchmarks/calibrate_xu2017.py` prints the figures).
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np
from numba import njit

#: coil channels: two radial bearings, X and Y each
CHANNELS = 4


def power_W(ix_A: np.ndarray, iy_A: np.ndarray, v: Mapping[str, Any]) -> np.ndarray:
    """Supply power over time, W."""
    return v["base_power_W"] + v["coil_resistance_ohm"] * (CHANNELS / 2) * (np.square(ix_A) + np.square(iy_A))


def supply_current_A(power: np.ndarray, v: Mapping[str, Any]) -> np.ndarray:
    return power / v["bus_voltage_V"]


def channel_power_W(out: np.ndarray, cols: tuple[int, int, int, int],
                    v: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """The same model over four channels that carry their own currents (the whole rotor):
    P = base_power_W + R·Σ_c i_c² with i_c the columns ``cols`` of a kernel's ``out`` array
    (samples × channels), and the supply current P / bus_voltage_V. Returns ``(P, I_supply)``."""
    p, s = np.empty(len(out)), np.empty(len(out))
    _channel_power(out, *cols, v["base_power_W"], v["coil_resistance_ohm"], v["bus_voltage_V"], p, s)
    return p, s


@njit(cache=True)
def _channel_power(out, c0, c1, c2, c3, base, r, v_bus, p, s):  # pragma: no cover - compiled
    # one compiled pass over the rows (numpy on the strided columns made ten temporaries, about
    # 6 ns/sample of a 20 kHz run); the sum is taken in the order numpy's sum() took it
    for k in range(out.shape[0]):
        a, b, c, d = out[k, c0], out[k, c1], out[k, c2], out[k, c3]
        p[k] = base + r * (((0.0 + a * a) + b * b) + c * c + d * d)
        s[k] = p[k] / v_bus
