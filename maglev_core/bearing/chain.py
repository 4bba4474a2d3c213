"""The Xu 2017 bearing's sampled loop, declared once (issue 9): blocks in kernel order.

Per sample and axis the kernel runs (Fig. 2, 3, 5 of Xu 2017)::

    x ──[sensor]── e = −k_s·(x + x_r) ──(+ [cg] C_g(i))──[pid] C_t── u ──(+ [rc] −k_rc·C_f·R(i))
      ──[notch] N(u)──[delay]── [amplifier] i_cmd = clip(k_w·u) ──[plant] ZOH (x, v, i)

Controller blocks say how they are wired with ``signal = (input, output)`` and ``combine``:
``"add"`` adds the block's output to the signal ``output`` (sensor and C_g build the error e,
the repetitive path adds to u), ``"series"`` replaces ``output`` by the block applied to
``input`` (the PID turns e into u). The linear analysis (``analysis/bearing/loops.py``,
``frequency.py``) folds over :data:`CONTROLLER` in this order with an ``enabled`` set; the
kernel (``kernel.py``) takes every index from :data:`LAYOUT`.

Switchable blocks name their boolean Param (``switch``). What a block does when switched
off / on and at touchdown is declared here and implemented in the block's hook section of
``kernel.run``; today C_g and the repetitive controller forget their state when switched
off (so switching on starts clean) and everything keeps running at touchdown.
"""

from __future__ import annotations

import math
from typing import Any, Iterable, Mapping

import numpy as np

from ..layout import BUMPLESS, HOLD, RESET, RUN, Block, Layout
from . import integral_feedback, notch, pid, plant, repetitive

#: controller states are clamped to this many times the voltage that saturates the amplifier
U_MAX_FACTOR = 10.0
#: numerical-stability caps of the held contact force: k·h²/m and c·h/m
CONTACT_KH2_M = 0.25
CONTACT_CH_M = 0.5

#: inputs of the controller (what it measures)
INPUTS = ("x", "i")


def _gain(k: float, dt: float):
    import control

    return control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[k]], dt)


# ---------------------------------------------------------------------------- coefficients
def _clock(v, dt):
    return dt, v["enable_at_s"]


def _plant(v, dt):
    ad, bd = plant.discretize(v, dt)
    return (*ad.ravel(), *bd.ravel(), plant.gravity_force_N(v))


def _disturbance(v, dt):
    w = 2.0 * math.pi * v["speed_hz"]
    f_unb = v["mass_kg"] * v["unbalance_um"] * 1e-6 * w * w
    chi = math.radians(v["unbalance_phase_deg"]) + 0.5 * w * dt   # unbalance at mid-step
    ro = [(v[f"runout{h}_um"] * 1e-6, math.radians(v[f"runout{h}_phase_deg"])) for h in (1, 2, 3)]
    return (w * dt, f_unb * math.cos(chi), f_unb * math.sin(chi),
            *(a * math.cos(p) for a, p in ro), *(a * math.sin(p) for a, p in ro))


def _contact(v, dt):
    # the contact force is held over a sample; soften it where the sample period is too long
    # for it to stay numerically stable (k·h²/m and c·h/m well below 1)
    m = v["mass_kg"]
    return (v["clearance_um"] * 1e-6, min(v["contact_stiffness_N_per_m"], CONTACT_KH2_M * m / dt**2),
            min(v["contact_damping_N_s_per_m"], CONTACT_CH_M * m / dt), m, v["contact_friction"])


def _pid(v, dt):
    return pid.coefficients(v["kp"], v["ki"], v["kd"], v["kd_filter_hz"], dt)


def _rc(v, dt):
    return (v["krc"], *repetitive.lowpass_coefficients(v["omega_L_rad_s"], dt),
            *repetitive.lead_coefficients(v["amp_bandwidth_rad_s"], v["kop"], dt),
            repetitive.delay_samples(v["speed_hz"], v["omega_L_rad_s"], dt))


def _amplifier(v, dt):
    return v["amp_gain_A_per_V"], v["current_limit_A"], U_MAX_FACTOR * v["current_limit_A"] / v["amp_gain_A_per_V"]


# ---------------------------------------------------------------------------- transfer functions
def _rc_sampled(v, dt):
    """i → −k_rc·C_f·R(i), sampled exactly as the kernel (internal model, then lead)."""
    import control

    r = repetitive.internal_model_ss(v["speed_hz"], v["omega_L_rad_s"], dt)
    cf = control.ss(repetitive.lead_tf(v["amp_bandwidth_rad_s"], v["kop"], dt))
    return _gain(-v["krc"], dt) * cf * r


CLOCK = Block("clock", params=("enable_at_s",), global_state=("t",), coefs=("dt", "t_enable"),
              coefficients=_clock, doc="sample period; the enabled parts switch on at t ≥ t_enable")
PLANT = Block("plant", params=("mass_kg", "current_stiffness_N_per_A", "position_stiffness_N_per_m",
                               "amp_bandwidth_rad_s"),
              state=("x", "v", "i"), coefs=("ad[9]", "bd[6]", "fgrav"), coefficients=_plant,
              doc="exact ZOH of eq. 1-2 with the amplifier lag (Ad 3x3, Bd 3x2 row-major), gravity")
DISTURBANCE = Block("disturbance", params=("speed_hz", "mass_kg", "unbalance_um", "unbalance_phase_deg",
                                           *(f"runout{h}_{q}" for h in (1, 2, 3) for q in ("um", "phase_deg"))),
                    global_state=("theta",), coefs=("dtheta", "f_unb_c", "f_unb_s", "ro_c[3]", "ro_s[3]"),
                    coefficients=_disturbance, doc="rotor angle, unbalance force, runout (eq. 1-3)")
CONTACT = Block("contact", params=("clearance_um", "contact_stiffness_N_per_m", "contact_damping_N_s_per_m",
                                   "mass_kg", "contact_friction"),
                global_state=("n_touch",), coefs=("clear", "kc", "cc", "m", "mu"), coefficients=_contact,
                doc="backup bearing: radial spring-damper beyond the clearance, Coulomb friction")
SENSOR = Block("sensor", params=("sensor_gain_V_per_m",), coefs=("ks",),
               coefficients=lambda v, dt: (v["sensor_gain_V_per_m"],),
               sampled_tf=lambda v, dt: _gain(-v["sensor_gain_V_per_m"], dt),
               sampled_poly=lambda v, dt: ([-v["sensor_gain_V_per_m"]], [1.0]),
               continuous_tf=lambda v: _gain(-v["sensor_gain_V_per_m"], 0),
               signal=("x", "e"), combine="add", doc="e = −k_s·(x + x_r)")
CG = Block("cg", params=("kg",), state=("gi",), coefs=("kg_dt",), switch="enable_cg",
           coefficients=lambda v, dt: (v["kg"] * dt,),
           sampled_tf=lambda v, dt: integral_feedback.transfer_function(v["kg"], dt),
           sampled_poly=lambda v, dt: integral_feedback.sampled_polys(v["kg"], dt),
           continuous_tf=lambda v: integral_feedback.continuous_transfer_function(v["kg"]),
           signal=("i", "e"), combine="add", label="C_g", on_switch_off=BUMPLESS, on_switch_on=BUMPLESS,
           on_touchdown=RESET,
           doc="C_g = k_g/s, integral positive current feedback (eq. 7-8)")
PID = Block("pid", params=("kp", "ki", "kd", "kd_filter_hz"), state=("integral", "deriv", "e_prev"),
            coefs=("kp", "ki_dt", "kd_dt", "alpha"), coefficients=_pid,
            sampled_tf=lambda v, dt: pid.transfer_function(v["kp"], v["ki"], v["kd"], v["kd_filter_hz"], dt),
            sampled_poly=lambda v, dt: pid.sampled_polys(v["kp"], v["ki"], v["kd"], v["kd_filter_hz"], dt),
            continuous_tf=lambda v: pid.continuous_transfer_function(v["kp"], v["ki"], v["kd"], v["kd_filter_hz"]),
            signal=("e", "u"), combine="series", on_touchdown=HOLD,
            doc="C_t, PID with filtered derivative (Fig. 2); with the lift-off logic its integrator "
                "holds while the amplifier clips or the rotor is in contact")
RC = Block("rc", params=("krc", "omega_L_rad_s", "amp_bandwidth_rad_s", "kop", "speed_hz"),
           state=("p", "d", "lead_x", "lead_y"), global_state=("widx",),
           coefs=("krc", "fl_a", "fl_b", "cf_b0", "cf_b1", "cf_a1", "ndelay"), switch="enable_rc",
           coefficients=_rc, sampled_tf=_rc_sampled, continuous_tf=None,   # e^(−T_p·s): frequency domain only
           signal=("i", "u"), combine="add", label="RC", on_switch_off=BUMPLESS, on_switch_on=BUMPLESS,
           on_touchdown=RESET,
           doc="plug-in repetitive control k_rc·C_f·R(−i) (Fig. 5, eq. 9-14), delay line in a buffer")
NOTCH = Block("notch", params=("notch_hz", "notch_track_order", "notch_width_hz", "notch_depth_db", "speed_hz"),
              state=("s1", "s2"), global_state=("mix",), coefs=("b0", "b1", "b2", "a1", "a2", "fade"),
              switch="enable_notch", coefficients=notch.coefficients, sampled_tf=notch.sampled_tf,
              sampled_poly=notch.sampled_polys,
              continuous_tf=notch.continuous_tf, signal=("u", "u"), combine="series", label="notch",
              on_switch_off=BUMPLESS, on_switch_on=BUMPLESS,
              doc="notch on the controller output, centre fixed or k × speed (notch.py)")
DELAY = Block("delay", params=("compute_delay_samples",), state=("u_prev",), coefs=("one",),
              coefficients=lambda v, dt: (float(v["compute_delay_samples"]),),
              doc="0 or 1 sample of computation delay on u (in the analysis: part of the sampled plant)")
AMPLIFIER = Block("amplifier", params=("amp_gain_A_per_V", "current_limit_A"), global_state=("n_sat",),
                  coefs=("kw", "ilim", "u_max"), coefficients=_amplifier,
                  doc="i_cmd = clip(k_w·u, ±current_limit); controller states clamp at ±u_max")

def _supervisor(v, dt):
    ramp = v["switch_ramp_s"]
    return (dt / ramp if ramp > 0 else 2.0,                  # ramp step per sample (≥ 1: a step)
            float(v["liftoff_logic"]), max(1.0, round(v["liftoff_hold_s"] / dt)),
            plant.dc_current_A(v) / v["amp_gain_A_per_V"])   # the PID-only levitation integrator


SUPERVISOR = Block("supervisor", params=("switch_ramp_s", "liftoff_logic", "liftoff_hold_s", "mass_kg",
                                         "current_stiffness_N_per_A", "amp_gain_A_per_V"),
                   global_state=("w_cg", "w_rc", "mode", "free_n", "sat_prev", "scheduled"),
                   coefs=("ramp_dw", "liftoff", "hold_n", "i_lift"), coefficients=_supervisor,
                   doc="issue 8: bumpless switching (C_g/RC contributions ramp over switch_ramp_s; the "
                       "scheduled switch-on at enable_at_s stays a step) and the lift-off logic — a "
                       "touchdown/levitation state machine with anti-windup: at touchdown the PID "
                       "integrator restarts from the PID-only levitation value and C_g/RC reset; the "
                       "integrators hold while the amplifier clips or the rotor is in contact; C_g/RC "
                       "ramp back in after liftoff_hold_s of levitation; RC runs only with C_g")

#: every block, in the kernel's order
BLOCKS = (CLOCK, SUPERVISOR, PLANT, DISTURBANCE, CONTACT, SENSOR, CG, PID, RC, NOTCH, DELAY, AMPLIFIER)
#: the controller blocks the linear analysis folds over (those with a transfer function role)
CONTROLLER = tuple(b for b in BLOCKS if b.signal is not None)
#: the kernel layout: two axes (X, Y) of per-axis state
LAYOUT = Layout(BLOCKS, channels=2)
#: names of the blocks that can be switched on and off
SWITCHABLE = tuple(b.name for b in BLOCKS if b.switch)


def enabled(v: Mapping[str, Any], on: Iterable[str] = (), off: Iterable[str] = ()) -> frozenset[str]:
    """Switchable blocks that are on in ``v``, with ``on`` forced on and ``off`` forced off."""
    return enabled_in(BLOCKS, v, on, off)


def enabled_in(blocks: Iterable[Block], v: Mapping[str, Any], on: Iterable[str] = (),
               off: Iterable[str] = ()) -> frozenset[str]:
    """:func:`enabled` over any chain's ``blocks`` (the rotor's reuses it)."""
    blocks = tuple(blocks)
    switchable = [b.name for b in blocks if b.switch]
    on, off = set(on), set(off)
    unknown = (on | off) - set(switchable)
    if unknown:
        raise ValueError(f"unknown switchable blocks {sorted(unknown)} (known: {', '.join(switchable)})")
    return frozenset(b.name for b in blocks if b.switch and (b.name in on or (bool(v[b.switch]) and b.name not in off)))


def fold(enabled: frozenset, leaf, gain, stack):
    """The controller [x, i] → u, folded over :data:`CONTROLLER` in order, in any algebra of
    linear systems in which ``a + b`` is the parallel sum (same inputs) and ``a * b`` the
    series connection (b first): python-control's (``analysis/bearing/loops.py``) or the
    verdict's numpy one (``analysis/bearing/statespace.py``).

    ``leaf(block)`` is the block's linear system, ``gain(k)`` a static gain, ``stack(systems)``
    the MISO system y = Σ_j systems_j(u_j) (one system per input of :data:`INPUTS`). An
    ``"add"`` block adds its output to its signal (a switched-off one adds 0), a ``"series"``
    block replaces its output signal by itself applied to its input signal (a switched-off
    one is skipped: identity).
    """
    terms: dict[str, dict[str, Any]] = {}
    systems: dict[str, Any] = {}
    for b in CONTROLLER:
        src, out = b.signal
        on = b.switch is None or b.name in enabled
        if b.combine == "add" and out in systems:
            if on:
                systems[out] = systems[out] + stack([leaf(b) if n == src else gain(0.0) for n in INPUTS])
        elif b.combine == "add":
            terms.setdefault(out, {})[src] = leaf(b) if on else gain(0.0)
        elif b.combine == "series" and on:
            x = systems[src] if src in systems else stack([terms.get(src, {}).get(n, gain(0.0)) for n in INPUTS])
            systems[out] = leaf(b) * x
    return systems["u"]


#: blocks outside the linear loop the analysis models (time base, disturbance, backup bearing)
NOT_LINEAR = ("clock", "disturbance", "contact")


def linear_params(without_blocks: Iterable[str] = (), without_params: Iterable[str] = ()) -> frozenset[str]:
    """Params the linear analysis of the loop reads: those of every block in it (and switches),
    the sample rate, minus ``without_*`` (the dashboard's analysis cache keys)."""
    skip = set(NOT_LINEAR) | set(without_blocks)
    names = {"sample_rate_hz"}
    for b in BLOCKS:
        if b.name not in skip:
            names.update(b.params + ((b.switch,) if b.switch else ()))
    return frozenset(names - set(without_params))


def coefficients(v: Mapping[str, Any]) -> np.ndarray:
    """Kernel coefficient vector for parameter values ``v`` (layout: :data:`LAYOUT`)."""
    return LAYOUT.coefficients(v, 1.0 / v["sample_rate_hz"])
