"""Campbell diagram of the rotor's sampled closed loop: every rotor mode vs speed.

For each speed the closed loop (``closed_loop.build``, blocks as switched; the repetitive
controller is left out, see below) is formed and its eigenvalues z mapped to s = ln(z)/h.
The rotor modes are the oscillatory eigenvalues (Im s > 0) whose eigenvector moves the
rotor: its positions (µm) carry at least :data:`ROTOR_SHARE` of the norm of (positions,
currents), currents counted as the current that makes the force of 1 µm of magnet stiffness. Each is labelled by its shape,
cylindrical (centre-of-mass motion) or conical (tilt, as the displacement l·φ at the
bearings), and by its whirl: decomposing the planar motion x + i·y of the mode into
e^{+jωt} and e^{−jωt} parts, forward when the +jωt part (the spin's direction) is larger.

The repetitive controller's internal model adds a pole pair beside every harmonic of Ω
(hundreds of states at low speed); the Campbell diagram is therefore of PID + C_g +
cross-feedback as switched, and the repetitive loop's own stable band comes from
``analysis.bearing.speed_sweep`` (the cylindrical loop, which is exactly the bearing's).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ...rotor import model
from . import closed_loop

#: default speed grid: 31 speeds over 0 … 400 Hz
SPEEDS_HZ = np.linspace(0.0, 400.0, 31)
#: a mode is a rotor mode when its positions carry at least this share of the (position, current)
#: norm; what is left out are the controller's and amplifier's own modes (share ≈ 0)
ROTOR_SHARE = 0.03


def _classify(v: Mapping[str, Any], vec: np.ndarray) -> tuple[str, str, float]:
    za, zb = model.positions(v, "bearing")
    half = 0.5 * (zb - za)
    x, y, px, py = vec[0], vec[1], half * vec[2], half * vec[3]
    cyl = abs(x) ** 2 + abs(y) ** 2
    con = abs(px) ** 2 + abs(py) ** 2
    if cyl >= con:
        shape, a, b = "cylindrical", x, y
    else:
        shape, a, b = "conical", px, py
    fwd = abs(a + 1j * b)
    bwd = abs(a - 1j * b)
    whirl = "forward" if fwd >= bwd else "backward"
    pos = math.sqrt(cyl + con)
    cur_scale = v["position_stiffness_N_per_m"] * 1e-6 / v["current_stiffness_N_per_A"] / 1e-6
    cur = float(np.linalg.norm(vec[8:12])) / max(cur_scale, 1e-30)
    share = pos / math.hypot(pos, cur) if pos > 0 else 0.0
    return shape, whirl, share


def modes_at(v: Mapping[str, Any], speed_hz: float, cross: bool | None = None, controller=None) -> dict:
    """Rotor modes and the stability of the loop at one speed (``controller``: prebuilt,
    see ``closed_loop.channel_controller``)."""
    loop = closed_loop.build(v, speed_hz, rc=False, cross=cross, controller=controller)
    z, vecs = np.linalg.eig(loop.a)
    nz = np.abs(z) > 1e-12                 # z = 0: pure delays (s = −∞), not modes
    s = np.full(z.shape, -np.inf, dtype=complex)
    s[nz] = np.log(z[nz].astype(complex)) / loop.dt
    modes = []
    for k in np.flatnonzero(nz & (s.imag > 1e-3 * np.abs(s))):
        shape, whirl, share = _classify(v, vecs[:loop.n_plant, k])
        if share < ROTOR_SHARE:
            continue
        wn = abs(s[k])
        modes.append({"shape": shape, "whirl": whirl, "freq_hz": float(s[k].imag / (2 * math.pi)),
                      "damping": float(-s[k].real / wn), "growth_per_s": float(s[k].real),
                      "stable": bool(abs(z[k]) < 1.0)})
    modes.sort(key=lambda m: m["freq_hz"])
    return {"speed_hz": float(speed_hz), "stable": bool(np.max(np.abs(z)) < 1.0),
            "max_abs_z": float(np.max(np.abs(z))), "modes": modes}


def campbell(v: Mapping[str, Any], speeds_hz=None, cross: bool | None = None) -> dict:
    """Modes at every speed, the unstable stretches and the excitation lines (1×, 2×, 3×)."""
    speeds = SPEEDS_HZ if speeds_hz is None else np.asarray(speeds_hz, dtype=float)
    tracking = bool(v["enable_notch"]) and v["notch_track_order"] > 0   # a notch that follows the speed
    ctrl = None if tracking else closed_loop.channel_controller(v, False, 0.0)  # speed-independent without RC
    rows = [modes_at(v, float(sp), cross, ctrl) for sp in speeds]
    stretches = []
    for r in rows:
        if not r["stable"]:
            if stretches and stretches[-1][1] == prev:
                stretches[-1][1] = r["speed_hz"]
            else:
                stretches.append([r["speed_hz"], r["speed_hz"]])
        prev = r["speed_hz"]
    return {
        "speeds_hz": speeds.tolist(),
        "rows": rows,
        "unstable_stretches_hz": stretches,
        "excitation_orders": [1, 2, 3],
        "cross_feedback": bool(v["enable_cross"]) if cross is None else bool(cross),
    }


def stability_boundary_hz(v: Mapping[str, Any], lo: float = 0.0, hi: float = 400.0, cross: bool | None = None,
                          tol_hz: float = 0.1) -> float | None:
    """Lowest speed in [lo, hi] at which the loop (without repetitive control) loses stability
    (bisection after a 5 Hz scan), or None when stable throughout."""
    grid = np.arange(lo, hi + 1e-9, 5.0)
    prev = lo
    for sp in grid:
        if not modes_at(v, float(sp), cross)["stable"]:
            a, b = prev, float(sp)
            if a == b:
                return a
            while b - a > tol_hz:
                m = 0.5 * (a + b)
                if modes_at(v, m, cross)["stable"]:
                    a = m
                else:
                    b = m
            return b
        prev = float(sp)
    return None
