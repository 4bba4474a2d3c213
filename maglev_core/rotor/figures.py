"""The whole rotor's live figures (the dashboard's, over the last window of the traces): each
coil current's DC and peak-to-peak value, the offset at each bearing, the mean tilt of the
rigid rotor, the supply current and power (:mod:`maglev_core.metrics`, as the scenario report);
and every coordinate of its motion (:func:`coordinates`), whose trends the scenario's
stability verdict judges.

The rotor is rigid (``model``): its displacement along the axis is a straight line,
d(z) = c + t·z, fixed by the displacements at the two bearings (:func:`rigid_pose`); with d in
µm and z in m, the tilt t is in µrad.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from .. import metrics
from ..simulator import Traces

#: the four coil channels (bearing, axis), in the kernel's order
CHANNELS = ("ax", "ay", "bx", "by")


def rigid_pose(d_a: np.ndarray, d_b: np.ndarray, z_a: float, z_b: float) -> tuple[np.ndarray, np.ndarray]:
    """(shift at z = 0, tilt per metre) of the rigid rotor whose displacement is ``d_a`` at
    ``z_a`` and ``d_b`` at ``z_b`` (any unit, any number of components): d(z) = c + t·z."""
    t = (d_b - d_a) / (z_b - z_a)
    return d_a - t * z_a, t


def coordinates(tr: Traces, values: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """Every coordinate of the rigid rotor's motion in ``tr``: x and y at each bearing
    (``x_a_um`` …), the shift at the centre of mass and the tilt (:func:`rigid_pose`:
    ``x_cm_um``, ``y_cm_um``, ``tilt_x_urad``, ``tilt_y_urad``)."""
    za, zb = float(values["bearing_a_z_m"]), float(values["bearing_b_z_m"])
    out = {f"{a}_{e}_um": tr[f"{a}_{e}_um"] for e in "ab" for a in "xy"}
    for a in "xy":
        out[f"{a}_cm_um"], out[f"tilt_{a}_urad"] = rigid_pose(tr[f"{a}_a_um"], tr[f"{a}_b_um"], za, zb)
    return out


def live_metrics(tr: Traces, values: Mapping[str, Any], dt: float, seconds: float) -> dict[str, Any]:
    """The figures over the last ``round(seconds / dt)`` samples of ``tr``: ``current_A``
    (channel → (DC, p-p)), ``offset_um`` (bearing "A"/"B" → (x, y) means), ``tilt_urad``
    (x, y means), ``supply_current_A``, ``power_W``."""
    n = int(round(seconds / dt))
    last = {k: v[-n:] for k, v in tr.items()}
    offset = {e: (metrics.dc(last[f"x_{e.lower()}_um"]), metrics.dc(last[f"y_{e.lower()}_um"])) for e in "AB"}
    _, tilt = rigid_pose(np.array(offset["A"]), np.array(offset["B"]),
                         float(values["bearing_a_z_m"]), float(values["bearing_b_z_m"]))
    return {"current_A": {c: (metrics.dc(last[f"i_{c}_A"]), metrics.peak_to_peak(last[f"i_{c}_A"])) for c in CHANNELS},
            "offset_um": offset, "tilt_urad": (float(tilt[0]), float(tilt[1])),
            "supply_current_A": metrics.dc(last["supply_A"]), "power_W": metrics.dc(last["power_W"])}


__all__ = ["CHANNELS", "coordinates", "live_metrics", "rigid_pose"]
