"""Parameters of the Hu 2009 differential maglev table (paper section 4, Table 1, and what it leaves open).

Values live in ``assets/presets/hu2009.toml``; this module declares names, units, ranges and
meaning. Help texts cite the paper (eq., Table, section 4) or say "chosen" when the paper is
silent; docs/table.md explains every chosen value.

Controller units: the controllers work in *sensor volts* (8 V/mm) in and *amplifier volts*
out, so K_p is V/V, K_i is V/(V·s) and K_d is V·s/V. Roll and pitch loops (decoupling on)
use the corner-equivalent displacements b·α and a·β, also in sensor volts.
"""

from __future__ import annotations

from ..params import Param, ParamSpace

PLANT = "table & magnets"
DRIVE = "amplifier & sensor"
MISMATCH = "mismatch & payload"
CONTROL = "controller"
GAINS_Z = "gains: heave z"
GAINS_R = "gains: roll α"
GAINS_P = "gains: pitch β"
FUZZY = "fuzzy tuner"
LIMITS = "limits & touchdown"
POWER = "power model"
SCENARIO = "scenario"
SIM = "simulation"


def _gains(axis: str, group: str, what: str) -> tuple[Param, ...]:
    return (
        Param(f"kp_{axis}", "V/V", 0.0, 20.0, f"base proportional gain K_p0 of the {what} loop (eq. 28; chosen)",
              group=group, step=0.001, log=True),
        Param(f"ki_{axis}", "V/(V·s)", 0.0, 200.0, f"base integral gain K_i0 of the {what} loop (eq. 28; chosen)",
              group=group, step=0.01, log=True),
        Param(f"kd_{axis}", "V·s/V", 0.0, 0.1, f"base derivative gain K_d0 of the {what} loop (eq. 28; chosen)",
              group=group, step=1e-5, log=True),
    )


SPACE = ParamSpace("table", (
    # --- table and magnets: eq. 1, section 4 -------------------------------------------------
    Param("mass_kg", "kg", 0.1, 50.0, "table mass m (section 4: 1.24 kg)", group=PLANT, live=False),
    Param("bias_upper_A", "A", 0.0, 5.0, "upper-coil bias current I_0 (section 4: 1.1 A)", group=PLANT),
    Param("bias_lower_A", "A", 0.0, 5.0, "lower-coil bias current (section 4: 0.9 A)", group=PLANT),
    Param("turns", "", 10.0, 5000.0, "coil turns N (section 4: 400)", group=PLANT),
    Param("pole_area_cm2", "cm²", 1.0, 200.0,
          "pole area A in k = μ0·A·N²/4 (eq. 2; chosen 20 cm² so that k_i and k_x match section 4)", group=PLANT),
    Param("gap_mm", "mm", 0.5, 10.0, "nominal air gap C_0 (eq. 1; section 4: 2 mm)", group=PLANT, live=False),
    Param("a_mm", "mm", 5.0, 1000.0, "half spacing of the magnet pairs along x, a of eq. 18 (chosen)",
          group=PLANT, live=False),
    Param("b_mm", "mm", 5.0, 1000.0, "half spacing of the magnet pairs along y, b of eq. 17 (chosen)",
          group=PLANT, live=False),
    Param("J_roll_kg_m2", "kg·m²", 1e-5, 10.0, "inertia J_α about the x axis through the centre of mass (chosen)",
          group=PLANT, live=False),
    Param("J_pitch_kg_m2", "kg·m²", 1e-5, 10.0, "inertia J_β about the y axis through the centre of mass (chosen)",
          group=PLANT, live=False),
    # --- amplifier and sensor: section 4 ---------------------------------------------------------
    Param("amp_gain_A_per_V", "A/V", 0.01, 5.0, "transconductance amplifier gain (section 4: 344 mA/V)", group=DRIVE),
    Param("amp_bandwidth_hz", "Hz", 10.0, 20000.0, "first-order lag of the current amplifier (chosen)", group=DRIVE),
    Param("current_limit_A", "A", 0.01, 5.0, "limit on each pair's control current i (chosen)", group=DRIVE),
    Param("sensor_gain_V_per_mm", "V/mm", 0.1, 100.0, "eddy-current sensor gain (section 4: 8 V/mm)", group=DRIVE),
    # --- mismatch and payload ---------------------------------------------------------------------
    Param("payload_kg", "kg", 0.0, 20.0, "extra mass placed at the table centre (scenario; 0 = paper)",
          group=MISMATCH, live=False),
    Param("pair1_strength_pct", "%", -50.0, 50.0,
          "strength error of corner pair 1 (its k of eq. 1 scaled by 1 + x/100; 0 = identical pairs)", group=MISMATCH),
    Param("com_x_mm", "mm", -50.0, 50.0, "centre-of-mass offset from the table centre along x (0 = symmetric)",
          group=MISMATCH, live=False),
    Param("com_y_mm", "mm", -50.0, 50.0, "centre-of-mass offset from the table centre along y (0 = symmetric)",
          group=MISMATCH, live=False),
    # --- controller structure -------------------------------------------------------------------------
    Param("controller", "", kind="choice", choices=("pid", "fuzzy-pid"), group=CONTROL,
          help="fixed PID, or the fuzzy self-tuning PID of section 3 (eq. 26–28)"),
    Param("decoupling", "", kind="bool", group=CONTROL,
          help="on: three SISO loops z, α, β via eq. 16–22; off: four independent corner loops (heave gains)"),
    Param("pid_form", "", kind="choice", choices=("pid", "pi-d", "i-pd"), group=CONTROL,
          help="which terms see the set-point: pid = all, pi-d = D on measurement, i-pd = P and D on measurement"),
    Param("kd_filter_hz", "Hz", 10.0, 20000.0, "first-order filter on the derivative and on E_C (chosen)",
          group=CONTROL),
    *_gains("z", GAINS_Z, "heave"),
    *_gains("roll", GAINS_R, "roll (b·α)"),
    *_gains("pitch", GAINS_P, "pitch (a·β)"),
    # --- fuzzy tuner: section 3, Table 1 -----------------------------------------------------------
    Param("fuzzy_e_sign", "", kind="choice", choices=("y-r", "r-y"), group=FUZZY,
          help="what the tuner calls E: position minus set-point (y-r), or set-point minus position (r-y); "
               "the paper does not say (docs/table.md)"),
    Param("fuzzy_e_range_V", "V", 0.01, 100.0, "basic domain of E = ±this (Table 1: 3; quantisation factor 1)",
          group=FUZZY),
    Param("fuzzy_ec_range_V_per_ms", "V/ms", 0.001, 100.0,
          "basic domain of E_C = ±this (Table 1: 1, quantised ×3 onto [−3, 3])", group=FUZZY),
    Param("fuzzy_dkp_max", "V/V", 0.0, 100.0, "domain of ΔK_p = ±this (Table 1: 5)", group=FUZZY),
    Param("fuzzy_dki_max", "V/(V·s)", 0.0, 1000.0, "domain of ΔK_i = ±this (Table 1: 10)", group=FUZZY),
    Param("fuzzy_dkd_max", "V·s/V", 0.0, 1.0, "domain of ΔK_d = ±this (Table 1: 0.015)", group=FUZZY),
    Param("fuzzy_output_scale", "", 0.0, 1.0,
          "factor on all three output domains (chosen; 1 = Table 1 literally, which destabilises)", group=FUZZY,
          step=0.001),
    # --- limits and contact ------------------------------------------------------------------------
    Param("stop_gap_mm", "mm", 0.05, 5.0,
          "smallest air gap: mechanical stops touch when a corner's gap to either rail face is below this (chosen)",
          group=LIMITS, live=False),
    Param("contact_stiffness_N_per_m", "N/m", 1e4, 1e8, "stiffness of each corner stop (chosen)", group=LIMITS),
    Param("contact_damping_N_s_per_m", "N·s/m", 0.0, 1e4, "damping of each corner stop (chosen)", group=LIMITS),
    # --- power model --------------------------------------------------------------------------------------
    Param("coil_resistance_ohm", "Ω", 0.01, 100.0, "resistance of each of the 8 coils (chosen; copper loss i²R)",
          group=POWER),
    # --- scenario --------------------------------------------------------------------------------------
    Param("step_mm", "mm", -1.0, 1.0,
          "set-point step (the lift-off of Fig. 4): from −step_mm below the nominal gap up to it (chosen)",
          group=SCENARIO, live=False),
    Param("step_time_s", "s", 0.0, 600.0, "time of the set-point step", group=SCENARIO, live=False),
    Param("push_force_N", "N", 0.0, 500.0,
          "downward force pulse at the push point (chosen so the push displaces the table ≈ 0.2 mm)", group=SCENARIO),
    Param("push_duration_s", "s", 0.0001, 1.0, "length of the force pulse", group=SCENARIO),
    Param("push_time_s", "s", 0.0, 600.0, "start of the push in the scripted scenario", group=SCENARIO, live=False),
    Param("push_x_mm", "mm", -500.0, 500.0, "where the push acts, x from the table centre", group=SCENARIO),
    Param("push_y_mm", "mm", -500.0, 500.0, "where the push acts, y from the table centre", group=SCENARIO),
    # --- simulation -----------------------------------------------------------------------------------
    Param("sample_rate_hz", "Hz", 500.0, 50000.0, "controller sample rate (the DSP's; chosen)", group=SIM, live=False),
    Param("substeps", "", 1, 64, kind="int", group=SIM, live=False,
          help="mechanics/amplifier integration steps per sample (at least; raised so the stops are resolved)"),
    Param("warmup_s", "s", 0.0, 10.0,
          "run before t = 0 at the initial set-point so the scenario starts settled", group=SIM, live=False),
    Param("duration_s", "s", 0.001, 600.0, "length of the headless scenario", group=SIM, live=False),
), reference="hu2009")

_AXES = {"z": "heave z", "roll": "roll α", "pitch": "pitch β"}

#: What people read on the dashboard: (the paper's symbol, a few plain words) per parameter;
#: ``Param.label`` makes "K_p0 · heave z proportional gain [V/V]" of it.
LABELS = {
    "mass_kg": ("m", "table mass"),
    "bias_upper_A": ("I_0", "upper-coil bias current"),
    "bias_lower_A": ("", "lower-coil bias current"),
    "turns": ("N", "coil turns"),
    "pole_area_cm2": ("A", "pole area"),
    "gap_mm": ("C_0", "nominal air gap"),
    "a_mm": ("a", "half spacing of the pairs along x"),
    "b_mm": ("b", "half spacing of the pairs along y"),
    "J_roll_kg_m2": ("J_α", "roll inertia"),
    "J_pitch_kg_m2": ("J_β", "pitch inertia"),
    "amp_gain_A_per_V": ("", "amplifier gain"),
    "amp_bandwidth_hz": ("", "amplifier bandwidth"),
    "current_limit_A": ("", "control current limit"),
    "sensor_gain_V_per_mm": ("", "sensor gain"),
    "payload_kg": ("", "payload at the centre"),
    "pair1_strength_pct": ("", "strength error of corner pair 1"),
    "com_x_mm": ("", "centre-of-mass offset along x"),
    "com_y_mm": ("", "centre-of-mass offset along y"),
    "controller": ("", "controller"),
    "decoupling": ("", "decoupling (z, α, β loops)"),
    "pid_form": ("", "which terms see the set-point"),
    "kd_filter_hz": ("", "derivative filter cut-off"),
    **{f"k{t}_{axis}": (f"K_{t}0", f"{what} {term} gain")
       for axis, what in _AXES.items()
       for t, term in (("p", "proportional"), ("i", "integral"), ("d", "derivative"))},
    "fuzzy_e_sign": ("E", "error sign convention"),
    "fuzzy_e_range_V": ("E", "error domain ±"),
    "fuzzy_ec_range_V_per_ms": ("E_C", "error-rate domain ±"),
    "fuzzy_dkp_max": ("ΔK_p", "fuzzy proportional range ±"),
    "fuzzy_dki_max": ("ΔK_i", "fuzzy integral range ±"),
    "fuzzy_dkd_max": ("ΔK_d", "fuzzy derivative range ±"),
    "fuzzy_output_scale": ("", "fuzzy output scale"),
    "stop_gap_mm": ("", "smallest air gap (stops)"),
    "contact_stiffness_N_per_m": ("", "stop contact stiffness"),
    "contact_damping_N_s_per_m": ("", "stop contact damping"),
    "coil_resistance_ohm": ("R", "coil resistance"),
    "step_mm": ("", "set-point step"),
    "step_time_s": ("", "time of the step"),
    "push_force_N": ("", "push force"),
    "push_duration_s": ("", "push length"),
    "push_time_s": ("", "time of the push"),
    "push_x_mm": ("", "push point x"),
    "push_y_mm": ("", "push point y"),
    "sample_rate_hz": ("", "controller sample rate"),
    "substeps": ("", "integration steps per sample"),
    "warmup_s": ("", "settling run before t = 0"),
    "duration_s": ("", "scenario length"),
}
SPACE = SPACE.labelled(LABELS)
