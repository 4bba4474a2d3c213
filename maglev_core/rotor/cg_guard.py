"""C_g (the zero-power current integral, Xu 2017 eq. 7–8) held off near the rotor's cylindrical resonance.

C_g drives the coils' DC current to zero by letting the rotor sit where the permanent magnets
carry the load: the zero-power offset k_i·i_dc/k_x per channel (≈ 60 µm on x and y at each
bearing of ``xu2017-rotor``, 86 µm radially). It also softens the loop: with C_g the cylindrical
rigid-body mode sits at 44 Hz with ζ 0.13, and its 1× response to the unbalance and runout
(``analysis.rotor.response.one_x``: 82 µm at 40 Hz, 98 µm at 44 Hz, against 42 / 38 µm with the
PID alone) added to the offset reaches the 150 µm backup clearance: a steady run at 40 Hz
touches down once C_g is switched on. A machine builder does not enter the zero-power mode
at a speed where its orbit reaches the backup bearing; the rotor then stays on the stiffer
PID-only loop there (as the paper's levitation starts), with its DC current.

So the steady scenario holds C_g off at the set speed where the predicted orbit with C_g,
|zero-power offset| + the largest 1× amplitude (linear, the loop with C_g as switched, without
RC) exceeds ``cg_guard_clearance_fraction`` of ``clearance_um`` at either bearing
(:func:`predicted_orbit_um`, :func:`held_off`). RC then stays off too (it runs only with C_g,
``rc_guard.held_off``). The decision is kept on disk like RC's (``rc_guard.kept``).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from . import model, rc_guard


def zero_power_offset_um(v: Mapping[str, Any]) -> np.ndarray:
    """Per channel (A-x, A-y, B-x, B-y): the offset at which the magnets carry the channel's
    PID-only DC load, k_i·i_dc/k_x (µm; C_g's steady state with the DC current zero)."""
    return model.dc_currents_A(v) * v["current_stiffness_N_per_A"] / v["position_stiffness_N_per_m"] * 1e6


def predicted_orbit_um(v: Mapping[str, Any], speed_hz: float) -> tuple[float, float]:
    """(A, B): |zero-power offset| + the largest 1× amplitude of the bearing's two axes (µm), the
    loop with C_g on, RC off, the other blocks as switched (``analysis.rotor.response.one_x``)."""
    from ..analysis.rotor import response

    one = response.one_x(dict(v, enable_cg=True), speed_hz, rc=False)
    off = zero_power_offset_um(v)
    return tuple(float(math.hypot(off[2 * j], off[2 * j + 1]) + max(one[f"{p}x_um"], one[f"{p}y_um"]))
                 for j, p in enumerate("ab"))


def held_off(v: Mapping[str, Any]) -> str | None:
    """Why the steady scenario holds C_g off at the set speed, or None when it runs as switched."""
    if not v["enable_cg"]:
        return None
    speed = float(v["speed_hz"])
    limit = float(v["cg_guard_clearance_fraction"]) * float(v["clearance_um"])

    def decide() -> str | None:
        orbit = predicted_orbit_um(v, speed)
        if max(orbit) <= limit:
            return None
        return (f"C_g held off at {speed:g} Hz: with it the orbit would reach {max(orbit):.0f} µm (zero-power "
                f"offset + 1× response near the cylindrical resonance), over {limit:.0f} µm "
                f"(cg_guard_clearance_fraction × clearance)")

    return rc_guard.kept(v, decide, kind="cg")


def held_bands(v: Mapping[str, Any], step_hz: float = 1.0, lo_hz: float = 10.0,
               hi_hz: float = 400.0) -> list[tuple[float, float]]:
    """Speed bands (Hz, on a ``step_hz`` grid from ``lo_hz`` to ``hi_hz``) where :func:`held_off`
    holds C_g off: the first and last grid speed of each run of held speeds (for tables and docs;
    the decision itself is made at the set speed)."""
    if not v["enable_cg"]:
        return []
    limit = float(v["cg_guard_clearance_fraction"]) * float(v["clearance_um"])
    bands: list[tuple[float, float]] = []
    for sp in np.arange(lo_hz, hi_hz + 1e-9, step_hz):
        if max(predicted_orbit_um(v, float(sp))) > limit:
            if bands and abs(bands[-1][1] - (sp - step_hz)) < 1e-9:
                bands[-1] = (bands[-1][0], float(sp))
            else:
                bands.append((float(sp), float(sp)))
    return bands


__all__ = ["held_bands", "held_off", "predicted_orbit_um", "zero_power_offset_um"]
