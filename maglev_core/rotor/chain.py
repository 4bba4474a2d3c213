"""The whole rotor's sampled loop, declared once (issues 9 and 12): blocks in kernel order.

The third user of :mod:`maglev_core.layout`, with four channels (A-x, A-y, B-x, B-y): per
channel the bearing's own controller blocks, **the same declarations** as
``bearing/chain.py`` (sensor, C_g, PID, RC, notch, delay, amplifier, the clock and the
supervisor — the same Params, coefficient functions, transfer functions and switch
behaviour), around the rotor's own blocks::

    4-DOF plant (q, q̇ global; coil current per channel) ── geometry (bearing, sensor, backup planes)
    sensors s_c = k_s·(x + z_s·φ + runout) ──[map to the bearing planes]──[cg]──[pid]── u ──(+ [rc])──[notch]──(+ [cross] ±δ·Ω)
      ──[delay]──[amplifier] i_cmd = clip(k_w·u)  per channel;
    disturbance (static + couple unbalance, runout per sensor), gimbal moment, two backup bearings;
    run-up: the speed ramps, the ZOH is interpolated, the RC delay and a tracking notch are retuned.

Per channel in the layout: the plant's coil current and every controller state; global: the
mechanical state q, q̇ (8), the rotor angle, the switches' ``active`` flags, the supervisor's
state machine, the cross-feedback's tilt signals and the run-up's speed. ``rotor/kernel.py``
takes every index from :data:`LAYOUT`.

What a bearing block declares about switching and touchdown holds here unchanged: the
supervisor ramps C_g and RC in and out (``switch_ramp_s``), the lift-off logic holds the
integrators and resets C_g/RC at a touchdown, the notch fades.
"""

from __future__ import annotations

import math
from typing import Any, Iterable, Mapping

import numpy as np

from ..bearing import chain as bearing
from ..bearing.chain import CONTACT_CH_M, CONTACT_KH2_M
from ..layout import Block, Layout
from . import cross_feedback, model

#: speed spacing of the ZOH grid interpolated during a run-up
GRID_DHZ = 1.0
#: lowest centre of a speed-tracking notch during a run-up (notch_hz's own lower bound)
NOTCH_MIN_HZ = 10.0


# ---------------------------------------------------------------------------- coefficients
def mech_rows(v: Mapping[str, Any], dt: float, speed_hz: float) -> tuple[np.ndarray, float, float]:
    """Mechanical rows of [Ad | Bd] (8 × 20, flattened) and the amplifier's (IA, IB)."""
    ad, bd = model.discretize(v, dt, speed_hz)
    rows = np.hstack([ad[:8], bd[:8]])
    return rows.ravel(), float(ad[8, 8]), float(bd[8, 0])


def _plant(v, dt):
    rows, ia, ib = mech_rows(v, dt, v["speed_hz"])
    return (*rows, ia, ib, model.gravity_force_N(v), *(model.dc_currents_A(v) / v["amp_gain_A_per_V"]))


def _geometry(v, dt):
    return (*model.positions(v, "bearing"), *model.sensor_planes(v), *model.positions(v, "backup"),
            *model.sensor_map_2x2(v).ravel())


def effective_mass_kg(v: Mapping[str, Any], z: float) -> float:
    """Mass the rotor presents at axial position z: 1/m_eff = 1/m + z²/J_t."""
    return 1.0 / (1.0 / v["mass_kg"] + z * z / v["transverse_inertia_kg_m2"])


def _contact(v, dt):
    # the bearing's law per backup plane, softened (as the bearing's) for the mass the rotor presents there
    meffs = [effective_mass_kg(v, z) for z in model.positions(v, "backup")]
    meff = min(meffs)
    return (v["clearance_um"] * 1e-6, min(v["contact_stiffness_N_per_m"], CONTACT_KH2_M * meff / dt**2),
            min(v["contact_damping_N_s_per_m"], CONTACT_CH_M * meff / dt), *meffs, v["contact_friction"])


def _disturbance(v, dt):
    ro = []
    # runout: sensor A the bearing's pattern, sensor B scaled and turned
    for scale, turn in ((1.0, 0.0), (v["runout_b_scale"], math.radians(v["runout_b_phase_deg"]))):
        amp = [scale * v[f"runout{h + 1}_um"] * 1e-6 for h in range(3)]
        ph = [math.radians(v[f"runout{h + 1}_phase_deg"]) + turn for h in range(3)]
        ro += [a * math.cos(p) for a, p in zip(amp, ph)] + [a * math.sin(p) for a, p in zip(amp, ph)]
    jp, jt = v["polar_inertia_kg_m2"], v["transverse_inertia_kg_m2"]
    return (v["mass_kg"] * v["unbalance_um"] * 1e-6, math.radians(v["unbalance_phase_deg"]),
            (jt - jp) * v["couple_unbalance_urad"] * 1e-6, math.radians(v["couple_unbalance_phase_deg"]), *ro)


def _gimbal(v, dt):
    return model.gimbal_moment_Nm(v), v["polar_inertia_kg_m2"] * math.radians(v["gimbal_rate_deg_s"])


def _runup(v, dt):
    # ramp_on and the RC band are the simulator's (a run-up scenario), not Params: off / everywhere here
    return (v["speed_hz"], 0.0, v["runup_start_hz"], v["runup_top_hz"], v["runup_rate_hz_s"], GRID_DHZ,
            0.0, math.inf, 1.0 if v["rc_fade_s"] <= 0 else min(1.0, dt / v["rc_fade_s"]),
            float(v["notch_track_order"]), float(v["notch_width_hz"]), float(v["notch_depth_db"]))


# ---------------------------------------------------------------------------- the rotor's own blocks
PLANT = Block("plant", params=("mass_kg", "polar_inertia_kg_m2", "transverse_inertia_kg_m2", "bearing_a_z_m",
                               "bearing_b_z_m", "current_stiffness_N_per_A", "position_stiffness_N_per_m",
                               "amp_bandwidth_rad_s", "amp_gain_A_per_V", "speed_hz"),
              state=("i",), global_state=(f"q[{model.N_MECH}]",),
              coefs=(f"pm[{model.N_MECH * (model.N_STATE + model.N_INPUT)}]", "ia", "ib", "fgrav",
                     f"i_lift[{len(model.CHANNELS)}]"),
              coefficients=_plant,
              doc="4-DOF ZOH at the set speed (model.py): 8 mechanical rows of [Ad | Bd] over [q, q̇, i(4), "
                  "i_cmd(4), F_x, F_y, M_x, M_y], the amplifier lag i' = ia·i + ib·i_cmd, gravity per axis, "
                  "and per channel the PID-only levitation integrator (the lift-off logic's restart value)")
GEOMETRY = Block("geometry", params=(*(f"{k}_{e}_z_m" for k in ("bearing", "sensor", "backup") for e in "ab"),
                                     "sensors_collocated", "sensor_transform"),
                 coefs=("zb[2]", "zs[2]", "zc[2]", "smap[4]"), coefficients=_geometry,
                 doc="axial positions of the bearing, sensor (as measured: model.sensor_planes) and backup "
                     "planes A, B; the sensor map M (2×2, model.sensor_map_2x2) per axis")
DISTURBANCE = Block("disturbance", params=("mass_kg", "unbalance_um", "unbalance_phase_deg", "polar_inertia_kg_m2",
                                           "transverse_inertia_kg_m2", "couple_unbalance_urad",
                                           "couple_unbalance_phase_deg", "runout_b_scale", "runout_b_phase_deg",
                                           *(f"runout{h}_{q}" for h in (1, 2, 3) for q in ("um", "phase_deg"))),
                    global_state=("theta",), coefs=("unb_me", "unb_ph", "cpl", "cpl_ph", "ro[12]"),
                    coefficients=_disturbance,
                    doc="rotor angle; static m·ε and couple (J_t − J_p)·τ unbalance (× Ω² in the kernel); runout "
                        "per sensor (x_ri·cos α_ri ×3, x_ri·sin α_ri ×3 for A, then B)")
GIMBAL = Block("gimbal", params=("polar_inertia_kg_m2", "gimbal_rate_deg_s", "speed_hz"), coefs=("m", "per_w"),
               coefficients=_gimbal, doc="J_p·Ω·ω_g at the set speed, and J_p·ω_g (× Ω during a run-up)")
CONTACT = Block("contact", params=("clearance_um", "contact_stiffness_N_per_m", "contact_damping_N_s_per_m",
                                   "mass_kg", "transverse_inertia_kg_m2", "backup_a_z_m", "backup_b_z_m",
                                   "contact_friction"),
                global_state=("n_touch",), coefs=("clear", "kc", "cc", "meff[2]", "mu"), coefficients=_contact,
                doc="two backup bearings, each the bearing's law (bearing/contact.py) at its plane")
CROSS = Block("cross", params=("cross_velocity_gain", "cross_disp_gain_Nm_s_per_rad", "polar_inertia_kg_m2",
                               "current_stiffness_N_per_A", "amp_gain_A_per_V", "sensor_gain_V_per_m",
                               *GEOMETRY.params),
              global_state=("xs_prev", "ys_prev", "xrate", "yrate"), coefs=("kv", "kd"), switch="enable_cross",
              coefficients=lambda v, dt: cross_feedback.gains(v), label="cross",
              doc="gyroscopic cross-feedback (cross_feedback.py): ±δ·Ω on the B/A channels of each plane")
RUNUP = Block("runup", params=("speed_hz", "runup_start_hz", "runup_top_hz", "runup_rate_hz_s", "rc_fade_s",
                               "notch_track_order", "notch_width_hz", "notch_depth_db"),
              global_state=("speed_now", "rc_gain", "ndelay_now"),
              coefs=("speed", "ramp_on", "start", "top", "rate", "grid_dhz", "band_lo", "band_hi", "fade_step",
                     "notch_track", "notch_width", "notch_depth"),
              coefficients=_runup,
              doc="run-up / coast-down: speed profile, ZOH interpolated on a speed grid, RC delay retuned and "
                  "RC faded in only inside its stable band, a speed-tracking notch retuned every sample")

#: every block, in the kernel's order; the bearing's declarations where the block is the bearing's
BLOCKS = (bearing.CLOCK, bearing.SUPERVISOR, RUNUP, PLANT, GEOMETRY, DISTURBANCE, GIMBAL, CONTACT, bearing.SENSOR,
          bearing.CG, bearing.PID, bearing.RC, bearing.NOTCH, CROSS, bearing.DELAY, bearing.AMPLIFIER)
#: the kernel layout: four channels A-x, A-y, B-x, B-y of per-channel state
LAYOUT = Layout(BLOCKS, channels=len(model.CHANNELS))
#: names of the blocks that can be switched on and off
SWITCHABLE = tuple(b.name for b in BLOCKS if b.switch)


def enabled(v: Mapping[str, Any], on: Iterable[str] = (), off: Iterable[str] = ()) -> frozenset[str]:
    """Switchable blocks that are on in ``v`` (the bearing's rule over this chain's switches)."""
    return bearing.enabled_in(BLOCKS, v, on, off)


def coefficients(v: Mapping[str, Any]) -> np.ndarray:
    """Kernel coefficient vector for parameter values ``v`` (layout: :data:`LAYOUT`)."""
    return LAYOUT.coefficients(v, 1.0 / v["sample_rate_hz"])
