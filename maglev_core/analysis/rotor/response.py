"""Linear 1× response of the rotor loop: unbalance and runout at the rotor speed.

Forward-rotating excitation at Ω (static unbalance m·ε·Ω², couple unbalance (J_t−J_p)·χ·Ω²,
the 1× runout of both sensors) is applied to the sampled closed loop of ``closed_loop``
(without the repetitive controller, or with it where asked) and the steady response
(zI − A)⁻¹·B·u at z = e^{jΩh} read at the bearing planes (displacement) and the coils.
The kernel evaluates the unbalance at mid-step, which the input phase e^{jΩh/2} accounts for.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ...rotor import model
from . import closed_loop

CHANNELS = ("ax", "ay", "bx", "by")


def one_x(v: Mapping[str, Any], speed_hz: float, rc: bool = False, cross: bool | None = None) -> dict:
    """1× amplitudes (µm at the bearing planes, A in the coils) of the four channels at ``speed_hz``."""
    loop = closed_loop.build(v, speed_hz, rc=rc, cross=cross)
    w = 2.0 * math.pi * speed_hz
    h = loop.dt
    zc = np.exp(1j * w * h)
    mid = np.exp(1j * 0.5 * w * h)
    fu = v["mass_kg"] * v["unbalance_um"] * 1e-6 * w * w * np.exp(1j * math.radians(v["unbalance_phase_deg"]))
    mc = ((v["transverse_inertia_kg_m2"] - v["polar_inertia_kg_m2"]) * v["couple_unbalance_urad"] * 1e-6 * w * w
          * np.exp(1j * math.radians(v["couple_unbalance_phase_deg"])))
    # x = Re(F·e^{jθ}), y = Re(−j·F·e^{jθ}) (forward); mid-step evaluation
    force = np.array([fu, -1j * fu, mc, -1j * mc]) * mid
    # 1× runout: x_r = x_r1·sin(θ + α) = Re(−j·x_r1·e^{jα}·e^{jθ}), y: the same 90° later
    r1 = v["runout1_um"] * 1e-6 * np.exp(1j * math.radians(v["runout1_phase_deg"]))
    rb = r1 * v["runout_b_scale"] * np.exp(1j * math.radians(v["runout_b_phase_deg"]))
    runout = np.array([-1j * r1, -r1, -1j * rb, -rb])
    rhs = loop.b_force @ force + loop.b_runout @ runout
    n = loop.a.shape[0]
    x = np.linalg.solve(zc * np.eye(n) - loop.a, rhs)
    tb = model.plane_matrix(model.positions(v, "bearing"))
    disp = tb @ x[:4]
    cur = x[8:12]
    return {"speed_hz": float(speed_hz),
            **{f"{c}_um": float(abs(disp[k]) * 1e6) for k, c in enumerate(CHANNELS)},
            **{f"i_{c}_A": float(abs(cur[k])) for k, c in enumerate(CHANNELS)}}


def sweep(v: Mapping[str, Any], speeds_hz, rc_band: tuple[float, float] | None = None,
          cross: bool | None = None) -> list[dict]:
    """:func:`one_x` at each speed; with ``rc_band`` the repetitive controller is on inside it."""
    out = []
    for sp in speeds_hz:
        rc = bool(v["enable_rc"]) and rc_band is not None and rc_band[0] <= sp <= rc_band[1]
        out.append(one_x(v, float(sp), rc=rc, cross=cross))
    return out
