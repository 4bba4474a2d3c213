"""Stability badge of the Hu 2009 table for the dashboard: per axis (z, roll, pitch), the sampled
closed-loop poles of the base-gain PID loop (:func:`.loops.sampled_poles`, as table/kernel.py
runs it), with the levels of the bearing's verdict (:mod:`..bearing.verdict`):

* ``unstable`` — a pole on or outside the unit circle;
* ``marginal`` — the slowest mode decays slower than ``SLOW_DECAY_PER_S``;
* ``stable`` — otherwise. The table's level is its worst axis's.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ..bearing.verdict import SLOW_DECAY_PER_S
from ..common import to_s_plane
from . import loops

#: badge levels, best first
LEVELS = ("stable", "marginal", "unstable")


def table_badge(v: Mapping[str, Any]) -> dict:
    """``{"level", "axes": {axis: {"level", "detail", "worst_pole_hz", "growth_per_s", "gains"}}}``."""
    dt = 1.0 / v["sample_rate_hz"]
    axes = {}
    for j, axis in enumerate(loops.AXES):
        kp, ki, kd = loops.gains(v, axis)
        zp = loops.sampled_poles(v, j, kp, ki, kd)
        k = int(np.argmax(np.abs(zp)))
        s = complex(to_s_plane(zp[k:k + 1], dt)[0])
        f_hz, growth = abs(s.imag) / (2 * math.pi), s.real
        if abs(zp[k]) >= 1.0:
            level, detail = "unstable", f"pole at {f_hz:.1f} Hz grows at {growth:.3g} 1/s (|z| = {abs(zp[k]):.5f})"
        elif -growth < SLOW_DECAY_PER_S:
            level, detail = "marginal", f"slowest mode {f_hz:.1f} Hz decays at only {-growth:.3g} 1/s"
        else:
            level, detail = "stable", f"slowest mode {f_hz:.1f} Hz decays at {-growth:.3g} 1/s"
        axes[axis] = {"level": level, "detail": detail, "worst_pole_hz": f_hz, "growth_per_s": growth,
                      "gains": [kp, ki, kd]}
    return {"level": max((a["level"] for a in axes.values()), key=LEVELS.index), "axes": axes}
