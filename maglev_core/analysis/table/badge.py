"""Stability badge of the Hu 2009 table for the dashboard: per axis (z, roll, pitch), the sampled
closed-loop poles of the base-gain PID loop (:func:`.loops.sampled_poles`, as table/kernel.py
runs it), with the levels of the bearing's verdict (:mod:`..bearing.verdict`):

* ``unstable`` — a pole on or outside the unit circle;
* ``marginal`` — the slowest mode decays slower than ``SLOW_DECAY_PER_S``;
* ``stable`` — otherwise. The table's level is its worst axis's.

:func:`track_range`: where along one gain's slider track its axis's loop is not unstable by this
badge (the others as set), for the dashboard's marks (issue 21).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ..bearing.verdict import SLOW_DECAY_PER_S
from ..common import to_s_plane, track_bands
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


#: the gains whose stable range the dashboard marks on their slider: every axis's K_p0, K_i0, K_d0
TRACKED = tuple(f"k{t}_{axis}" for axis in loops.AXES for t in "pid")


def track_range(v: Mapping[str, Any], name: str) -> dict:
    """Bands of ``name``'s slider track (its Param's range and scale) where its axis's sampled
    loop has no pole on or outside the unit circle — the badge's "unstable" boundary — with every
    other value as in ``v``: ``{"bands": [[lo, hi], …], "name", "axis"}``."""
    from ...table.params import SPACE

    axis = name.split("_", 1)[1]
    j = loops.AXES.index(axis)
    gains = list(loops.gains(v, axis))
    k = "pid".index(name[1])
    d0, *parts = loops.char_parts(v, j, 1.0 / v["sample_rate_hz"])   # as loops.sampled_poles, built once

    def ok(x: float) -> bool:
        g = list(gains)
        g[k] = x
        poles = np.roots(loops.poly_add(d0, *(gi * pi for gi, pi in zip(g, parts))))
        return float(np.max(np.abs(poles))) < 1.0

    return {"bands": track_bands(ok, SPACE[name]), "name": name, "axis": axis}
