"""The Hu 2009 table's sampled loop, declared once (issue 9): blocks in kernel order.

Per sample (kernel.step)::

    q ──[sensor] y_k = k_s·J·q ──[decoupling] eq. 16-18 ──[pid] (fuzzy-tuned, eq. 26-28) per loop
      ──[decoupling] eq. 19-22 ──[amplifier] i* = clip(k_a·u), first-order lag ──[magnets] eq. 1
      ──[mechanics] M·q̈ = Jᵀ·F + Q (+ [stops], [push]) over substeps

The table has one channel; its four controller loops are sized slots (loop j at ``+ j``).
:data:`LAYOUT` derives every index of ``kernel.py``; ``coefficients(values)`` fills the
coefficient vector block by block. The per-axis linear loops the analysis builds
(``analysis/table/loops.py``) are the PID block's transfer functions around the decoupled
plant.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ..discretise import zoh
from ..layout import RUN, Block, Layout
from .force_law import pair_constant
from .geometry import corners, gravity_load, kinematics, mass_matrix, point_load

SET_POINT_WEIGHTS = {"pid": (1.0, 1.0), "pi-d": (1.0, 0.0), "i-pd": (0.0, 0.0)}


def pair_constants(v: Mapping[str, Any]) -> np.ndarray:
    """k/4 of eq. 1 for the four pairs, pair 1 scaled by its strength error."""
    kq = np.full(4, pair_constant(v["pole_area_cm2"], v["turns"]))
    kq[0] *= 1.0 + v["pair1_strength_pct"] / 100.0
    return kq


def _mass(v):
    return mass_matrix(v["mass_kg"], v["J_roll_kg_m2"], v["J_pitch_kg_m2"], v["com_x_mm"] * 1e-3,
                       v["com_y_mm"] * 1e-3, v["payload_kg"])


def substeps_needed(v: Mapping[str, Any], M: np.ndarray, dt: float) -> int:
    """``substeps``, raised so that a corner on its stop is resolved (ω_c·h ≤ 0.3, c·h/m ≤ 0.3).

    ω_c² = k_c/m_k with m_k the table's effective mass at the stiffest corner, 1/(J_k·M⁻¹·J_kᵀ).
    """
    J = kinematics(v["a_mm"] * 1e-3, v["b_mm"] * 1e-3)
    inv_m = float(np.max(np.einsum("ki,ij,kj->k", J, np.linalg.inv(M), J)))
    w_c = math.sqrt(v["contact_stiffness_N_per_m"] * inv_m)
    damp = v["contact_damping_N_s_per_m"] * inv_m
    return max(int(v["substeps"]), math.ceil(dt * w_c / 0.3), math.ceil(dt * damp / 0.3))


# ---------------------------------------------------------------------------- coefficients
def _clock(v, dt):
    return dt, substeps_needed(v, _mass(v), dt)


def _amplifier(v, dt):
    nsub = substeps_needed(v, _mass(v), dt)
    tau = 1.0 / (2.0 * math.pi * v["amp_bandwidth_hz"])
    ad, bd = zoh(np.array([[-1.0 / tau]]), np.array([[1.0 / tau]]), dt / nsub)
    return ad[0, 0], bd[0, 0], v["amp_gain_A_per_V"], v["current_limit_A"]


def _magnets(v, dt):
    gap, stop = v["gap_mm"] * 1e-3, min(v["stop_gap_mm"], 0.95 * v["gap_mm"]) * 1e-3
    return (*pair_constants(v), v["bias_upper_A"], v["bias_lower_A"], gap, 0.2 * stop)


def _stops(v, dt):
    gap, stop = v["gap_mm"] * 1e-3, min(v["stop_gap_mm"], 0.95 * v["gap_mm"]) * 1e-3
    return gap - stop, v["contact_stiffness_N_per_m"], v["contact_damping_N_s_per_m"]


def _mechanics(v, dt):
    a, b = v["a_mm"] * 1e-3, v["b_mm"] * 1e-3
    qg = gravity_load(v["mass_kg"], v["com_x_mm"] * 1e-3, v["com_y_mm"] * 1e-3, v["payload_kg"])
    return (*np.linalg.inv(_mass(v)).ravel(), *qg, 10.0, 10.0 / min(a, b))


def _geometry(v, dt):
    xk, yk = corners(v["a_mm"] * 1e-3, v["b_mm"] * 1e-3)
    return (*xk, *yk)


def _pid(v, dt):
    tau_d = 1.0 / (2.0 * math.pi * v["kd_filter_hz"])
    gains = [v[f"{g}_{axis}"] for axis in ("z", "roll", "pitch") for g in ("kp", "ki", "kd")]
    return (*gains, tau_d / (tau_d + dt), 1.0 / (tau_d + dt), 2.0 * v["current_limit_A"] / v["amp_gain_A_per_V"])


def _fuzzy(v, dt):
    sign = -1.0 if v["fuzzy_e_sign"] == "y-r" else 1.0          # the kernel's e is r - y
    scale = v["fuzzy_output_scale"]
    return (1.0 if v["controller"] == "fuzzy-pid" else 0.0,
            sign * 3.0 / v["fuzzy_e_range_V"],                    # Table 1: factor 1 for ±3 V
            sign * 3.0 / (v["fuzzy_ec_range_V_per_ms"] * 1e3),    # Table 1: factor 3 for ±1 V/ms
            scale * v["fuzzy_dkp_max"], scale * v["fuzzy_dki_max"], scale * v["fuzzy_dkd_max"])


def _push(v, dt):
    return (v["push_force_N"], *point_load(v["push_x_mm"] * 1e-3, v["push_y_mm"] * 1e-3))


# ---------------------------------------------------------------------------- transfer functions
def _pid_sampled(v, dt, axis: str = "z"):
    """The kernel's discrete PID of ``axis`` (base gains), e → u."""
    from ..analysis.table.loops import gains, pid_sampled_parts

    kp, ki, kd = gains(v, axis)
    p, i, d = pid_sampled_parts(v, dt)
    return kp * p + ki * i + kd * d


def _pid_continuous(v, axis: str = "z"):
    from ..analysis.table.loops import gains, pid_continuous

    return pid_continuous(*gains(v, axis), v)


CLOCK = Block("clock", params=("sample_rate_hz", "substeps"), global_state=("t",), coefs=("dt", "nsub"),
              coefficients=_clock, doc="sample period, mechanics substeps per sample")
SENSOR = Block("sensor", params=("sensor_gain_V_per_mm",), coefs=("ks",),
               coefficients=lambda v, dt: (v["sensor_gain_V_per_mm"] * 1e3,), doc="corner sensors, V/m")
GEOMETRY = Block("geometry", params=("a_mm", "b_mm"), coefs=("xk[4]", "yk[4]"), coefficients=_geometry,
                 doc="corner positions (J of eq. 16-22)")
SETPOINT = Block("setpoint", params=("pid_form",), global_state=("ref",), coefs=("wp", "wd"),
                 coefficients=lambda v, dt: SET_POINT_WEIGHTS[v["pid_form"]],
                 doc="heave set-point and its weights in P and D")
DECOUPLING = Block("decoupling", params=(), switch="decoupling", doc="eq. 16-18 in, eq. 19-22 out")
PID = Block("pid", params=("kp_z", "ki_z", "kd_z", "kp_roll", "ki_roll", "kd_roll", "kp_pitch", "ki_pitch",
                           "kd_pitch", "kd_filter_hz", "current_limit_A", "amp_gain_A_per_V"),
            global_state=("int[4]", "xd[4]", "d[4]", "ep[4]", "ec[4]", "k_eff[3]"),
            coefs=("gain[9]", "dalpha", "dbeta", "imax"),
            coefficients=_pid, sampled_tf=_pid_sampled, continuous_tf=_pid_continuous,
            signal=("e", "u"), combine="series", on_touchdown=RUN,
            doc="PID per loop, filtered derivative, conditional integration (anti-windup)")
FUZZY = Block("fuzzy", params=("controller", "fuzzy_e_sign", "fuzzy_e_range_V", "fuzzy_ec_range_V_per_ms",
                               "fuzzy_output_scale", "fuzzy_dkp_max", "fuzzy_dki_max", "fuzzy_dkd_max"),
              coefs=("on", "fe", "fec", "dk[3]"), coefficients=_fuzzy,
              doc="fuzzy self-tuning of K_p, K_i, K_d (eq. 26-28, Table 1)")
AMPLIFIER = Block("amplifier", params=("amp_bandwidth_hz", "amp_gain_A_per_V", "current_limit_A"),
                  global_state=("i[4]", "sat"), coefs=("amp_a", "amp_b", "kamp", "ilim"), coefficients=_amplifier,
                  doc="i* = clip(k_a·u), first-order lag by ZOH per substep")
MAGNETS = Block("magnets", params=("pole_area_cm2", "turns", "pair1_strength_pct", "bias_upper_A", "bias_lower_A",
                                   "gap_mm", "stop_gap_mm"),
                coefs=("kq[4]", "bu", "bl", "gap", "gmin"), coefficients=_magnets, doc="eq. 1 per pair")
STOPS = Block("stops", params=("gap_mm", "stop_gap_mm", "contact_stiffness_N_per_m", "contact_damping_N_s_per_m"),
              global_state=("touch", "touch_samples"), coefs=("zstop", "kc", "cc"), coefficients=_stops,
              doc="corner stops as spring-dampers")
PUSH = Block("push", params=("push_force_N", "push_x_mm", "push_y_mm"), global_state=("left",),
             coefs=("force", "q[3]"), coefficients=_push, doc="the downward push pulse")
MECHANICS = Block("mechanics", params=("mass_kg", "J_roll_kg_m2", "J_pitch_kg_m2", "com_x_mm", "com_y_mm",
                                       "payload_kg", "a_mm", "b_mm"),
                  global_state=("q[3]", "v[3]", "diverged"), coefs=("minv[9]", "qg[3]", "vmax", "wmax"),
                  coefficients=_mechanics, doc="M·q̈ = Jᵀ·F + Q, semi-implicit Euler; non-finite guard")

BLOCKS = (CLOCK, SENSOR, GEOMETRY, SETPOINT, DECOUPLING, PID, FUZZY, AMPLIFIER, MAGNETS, STOPS, PUSH, MECHANICS)
CONTROLLER = tuple(b for b in BLOCKS if b.signal is not None)
LAYOUT = Layout(BLOCKS, channels=1)


def coefficients(v: Mapping[str, Any]) -> np.ndarray:
    """Kernel coefficient vector for parameter values ``v`` (layout: :data:`LAYOUT`)."""
    return LAYOUT.coefficients(v, 1.0 / v["sample_rate_hz"])
