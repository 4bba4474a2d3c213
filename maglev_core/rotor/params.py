"""Parameters of the whole Xu 2017 rotor: two radial bearings A and B, 4 DOF, gyroscopics.

Every bearing parameter (Table 1, the controller blocks, disturbances, limits, power model)
is the bearing system's own declaration (``maglev_core.bearing.params``), reused as is: the
same name means the same thing, now per channel (A-x, A-y, B-x, B-y all equal). The rotor
adds its inertia and geometry, the second sensor's runout, couple unbalance, the CMG gimbal
rate, the gyroscopic cross-feedback and the run-up scenario. Values: ``assets/presets/
xu2017-rotor.toml`` (base ``xu2017``); the inertias and planes are the machine description's
(``rotor/geometry.py``, docs/rotor.md).
"""

from __future__ import annotations

from ..bearing.params import DISTURBANCE, LOW_POWER, SIM
from ..bearing.params import SPACE as BEARING_SPACE
from ..params import Param, ParamSpace

ROTOR = "rotor geometry & inertia"
CROSS = "gyroscopic compensation"
GIMBAL = "CMG gimbal"
RUNUP = "run-up scenario"

#: the bearing and sensor planes stay at least 1 mm either side of the centre of mass (A < 0 < B):
#: coinciding planes leave the tilt unmeasured or unsupported (a division by z_B − z_A)
ROTOR_PARAMS = (
    Param("polar_inertia_kg_m2", "kg·m²", 1e-4, 2.0,
          "polar moment of inertia J_p about the spin axis (trimesh mass properties of the machine "
          "description rotor/geometry.py, real densities; docs/rotor.md)", group=ROTOR),
    Param("transverse_inertia_kg_m2", "kg·m²", 1e-4, 2.0,
          "transverse moment of inertia J_t about an axis through the centre of mass (same source)", group=ROTOR),
    Param("bearing_a_z_m", "m", -1.0, -0.001, "axial position of bearing A from the centre of mass", group=ROTOR),
    Param("bearing_b_z_m", "m", 0.001, 1.0, "axial position of bearing B from the centre of mass", group=ROTOR),
    Param("sensor_a_z_m", "m", -1.0, -0.001,
          "axial position of sensor A (as drawn; used unless sensors_collocated)", group=ROTOR),
    Param("sensor_b_z_m", "m", 0.001, 1.0, "axial position of sensor B", group=ROTOR),
    Param("sensors_collocated", "", kind="bool", group=ROTOR,
          help="sensors in the bearing planes (the paper's assumption); off: at sensor_a_z_m, sensor_b_z_m "
               "(as drawn, 28 mm inboard)"),
    Param("sensor_transform", "", kind="bool", group=ROTOR,
          help="the controller turns the two sensor planes' signals into the bearing planes' displacements "
               "before the per-channel blocks (the standard remedy for non-collocated sensors)"),
    Param("backup_a_z_m", "m", -1.0, 0.0, "axial position of backup bearing A", group=ROTOR),
    Param("backup_b_z_m", "m", 0.0, 1.0, "axial position of backup bearing B", group=ROTOR),
    Param("couple_unbalance_urad", "µrad", 0.0, 2000.0,
          "couple unbalance: tilt χ of the principal axis against the spin axis (moment (J_t−J_p)·χ·Ω²)",
          group=DISTURBANCE, step=1.0),
    Param("couple_unbalance_phase_deg", "deg", -180.0, 180.0, "phase of the couple unbalance", group=DISTURBANCE),
    Param("runout_b_scale", "", 0.0, 5.0,
          "runout of sensor B as a multiple of sensor A's pattern (its 1×, 2×, 3× runouts x_r1…x_r3; 1 = the same)",
          group=DISTURBANCE),
    Param("runout_b_phase_deg", "deg", -180.0, 180.0,
          "angle by which sensor B's runout pattern is turned against sensor A's", group=DISTURBANCE),
    Param("gimbal_rate_deg_s", "deg/s", -60.0, 60.0,
          "CMG gimbal rate ω_g (gimbal axis ⟂ spin, along x): the bearings react J_p·Ω·ω_g", group=GIMBAL,
          step=0.1),
    Param("enable_cross", "", kind="bool", group=CROSS,
          help="gyroscopic cross-feedback: a differential (tilt) command ∝ Ω times the other plane's tilt rate"),
    Param("cross_velocity_gain", "", 0.0, 2.0,
          "velocity cross-feedback as a fraction of J_p (1 cancels the gyroscopic moment J_p·Ω·φ̇ below "
          "the amplifier bandwidth)", group=CROSS, step=0.01),
    Param("cross_disp_gain_Nm_s_per_rad", "N·m·s/rad", -50.0, 50.0,
          "displacement cross-feedback: moment k·Ω·φ of the other plane's tilt", group=CROSS, step=0.1),
    Param("scenario", "", kind="choice", choices=("steady", "run-up"), group=RUNUP, live=False,
          help="steady: the xu2017 scenario on the whole rotor; run-up: speed ramps up and coasts down"),
    Param("runup_start_hz", "Hz", 0.0, 400.0, "speed at the start and end of the run-up", group=RUNUP, live=False),
    Param("runup_top_hz", "Hz", 10.0, 400.0, "top speed of the run-up", group=RUNUP, live=False),
    Param("runup_rate_hz_s", "Hz/s", 1.0, 2000.0, "speed ramp rate (up and down)", group=RUNUP, live=False),
    Param("cg_guard_clearance_fraction", "", 0.1, 1.0,
          "the steady scenario holds C_g (zero-power) off at a speed where its predicted orbit, zero-power offset "
          "+ 1× response, exceeds this fraction of the backup clearance (near the cylindrical resonance; "
          "rotor/cg_guard.py)", group=LOW_POWER, step=0.01),
    Param("rc_fade_s", "s", 0.0, 1.0,
          "the repetitive output fades in/out over this time when the speed enters/leaves its stable band",
          group=LOW_POWER),
)

SPACE = ParamSpace("rotor", tuple(BEARING_SPACE) + ROTOR_PARAMS, reference="xu2017-rotor")

__all__ = ["SPACE", "ROTOR_PARAMS", "SIM"]

#: (the symbol, a few plain words) per rotor parameter, as ``bearing.params.LABELS``
LABELS = {
    "polar_inertia_kg_m2": ("J_p", "polar moment of inertia"),
    "transverse_inertia_kg_m2": ("J_t", "transverse moment of inertia"),
    "bearing_a_z_m": ("z_A", "bearing A position"),
    "bearing_b_z_m": ("z_B", "bearing B position"),
    "sensor_a_z_m": ("z_sA", "sensor A position"),
    "sensor_b_z_m": ("z_sB", "sensor B position"),
    "sensors_collocated": ("", "sensors in the bearing planes (paper's assumption)"),
    "sensor_transform": ("", "sensor signals turned to the bearing planes"),
    "backup_a_z_m": ("", "backup bearing A position"),
    "backup_b_z_m": ("", "backup bearing B position"),
    "couple_unbalance_urad": ("τ", "couple unbalance (principal-axis tilt)"),
    "couple_unbalance_phase_deg": ("", "couple unbalance phase"),
    "runout_b_scale": ("", "sensor B runout, relative to A"),
    "runout_b_phase_deg": ("", "sensor B runout turned by"),
    "gimbal_rate_deg_s": ("ω_g", "CMG gimbal rate"),
    "enable_cross": ("", "gyroscopic cross-feedback on"),
    "cross_velocity_gain": ("c_v", "velocity cross-feedback (fraction of J_p)"),
    "cross_disp_gain_Nm_s_per_rad": ("k_d", "displacement cross-feedback"),
    "scenario": ("", "scenario"),
    "runup_start_hz": ("", "run-up start speed"),
    "runup_top_hz": ("", "run-up top speed"),
    "runup_rate_hz_s": ("", "run-up ramp rate"),
    "rc_fade_s": ("", "repetitive output fade time"),
    "cg_guard_clearance_fraction": ("", "C_g held off where its orbit exceeds this part of the clearance"),
}
SPACE = SPACE.labelled(LABELS)


#: bearing Params the rotor kernel does not run (name -> why), so that no interface offers them as
#: live controls. Empty since the rotor kernel runs the bearing's notch and supervisor blocks per
#: channel (rotor/chain.py); kept so that a future gap has one place to be declared.
NOT_RUN: dict[str, str] = {}
