"""How much payload the Hu 2009 table can carry: the pairs' lift at the current limit.

At the nominal gap (z = 0) each of the four differential pairs pushes up with eq. 1,
F(i) = (k/4)·[(I_u + i)²/C_0² − (I_l − i)²/C_0²]; the control current is limited to
``current_limit_A``. The table hangs levitated only if 4·F(i_max) ≥ (m + payload)·g, so

    payload_max = 4·F(i_max)/g − m.

This is a static bound (at the nominal gap, no margin for a step or a push, which need
current too): beyond it the table cannot be held at the set-point and rests on its stops.
"""

from __future__ import annotations

from typing import Any, Mapping

from .force_law import pair_constant, pair_force

G = 9.81


def lift_force_N(v: Mapping[str, Any], z_m: float = 0.0) -> float:
    """Upward force of all four pairs at corner displacement ``z_m`` (0 = nominal gap) with
    the control current at its limit."""
    kq = pair_constant(v["pole_area_cm2"], v["turns"])
    gap = v["gap_mm"] * 1e-3
    return 4.0 * float(pair_force.py_func(kq, v["bias_upper_A"], v["bias_lower_A"], v["current_limit_A"],
                                          z_m, gap, 1e-6))


def max_payload_kg(v: Mapping[str, Any], z_m: float = 0.0) -> float:
    """Largest payload the magnets can hold at ``z_m`` (≥ 0; 0 when even the empty table is
    too heavy)."""
    return max(0.0, lift_force_N(v, z_m) / G - float(v["mass_kg"]))


def liftoff_payload_kg(v: Mapping[str, Any]) -> float:
    """Largest payload for the scenario's lift-off: held at the lower start position
    (``step_mm`` below the nominal gap, where the upper gap is wider and the pull weaker)."""
    return max_payload_kg(v, -abs(float(v["step_mm"])) * 1e-3)
