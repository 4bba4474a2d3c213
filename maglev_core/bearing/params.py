"""Parameters of the Xu 2017 hybrid magnetic bearing (paper Table 1 and what it leaves open).

Values live in ``assets/presets/xu2017.toml``; this module declares names, units, ranges
and meaning. Groups follow the block diagram of the paper's Fig. 5.
"""

from __future__ import annotations

from ..params import Param, ParamSpace

PLANT = "rotor & bearing"
PID = "PID"
LOW_POWER = "low-power control"
NOTCH = "notch filter"
DISTURBANCE = "disturbance"
LIMITS = "limits & touchdown"
POWER = "power model"
SIM = "simulation"

SPACE = ParamSpace("bearing", (
    # --- plant, eq. 1-2 and Table 1 -------------------------------------------------------
    Param("mass_kg", "kg", 1.0, 100.0, "rotor mass m (Table 1)", group=PLANT),
    Param("current_stiffness_N_per_A", "N/A", 10.0, 2000.0,
          "current stiffness k_i of one bearing (Table 1); two bearings share the rotor", group=PLANT),
    Param("position_stiffness_N_per_m", "N/m", 0.0, 1e7,
          "negative position stiffness k_x of one bearing, from the permanent magnets (Table 1)", group=PLANT),
    Param("sensor_gain_V_per_m", "V/m", 1e3, 1e6, "displacement sensor gain k_s (Table 1)", group=PLANT),
    Param("amp_gain_A_per_V", "A/V", 0.01, 5.0, "power amplifier gain k_w of G_w(s) (Table 1)", group=PLANT),
    Param("amp_bandwidth_rad_s", "rad/s", 200.0, 50000.0,
          "power amplifier cut-off ω_w of G_w(s) = k_w·ω_w/(s+ω_w) (Table 1)", group=PLANT),
    # --- PID, C_t(s) ------------------------------------------------------------------------
    Param("kp", "V/V", 0.0, 5.0, "PID proportional gain k_p (Table 1)", group=PID, step=0.01, log=True),
    Param("ki", "1/s", 0.0, 500.0, "PID integral gain k_I (Table 1)", group=PID, step=0.1, log=True),
    Param("kd", "s", 0.0, 0.01, "PID derivative gain k_D (Table 1)", group=PID, step=1e-5, log=True),
    Param("kd_filter_hz", "Hz", 100.0, 20000.0,
          "cut-off of the derivative's first-order filter (not in the paper; see docs/models.md)", group=PID),
    # --- low-power parts, eq. 7-14 ---------------------------------------------------------------
    Param("enable_cg", "", kind="bool", group=LOW_POWER,
          help="current integral positive feedback C_g = k_g/s (eq. 8) on from enable_at_s"),
    Param("enable_rc", "", kind="bool", group=LOW_POWER,
          help="plug-in repetitive control (Fig. 5) on from enable_at_s"),
    Param("enable_at_s", "s", 0.0, 600.0,
          "time at which the enabled low-power parts switch on (the paper: 0.1 s)", group=LOW_POWER, live=False),
    Param("switch_ramp_s", "s", 0.0, 5.0,
          "switching C_g or RC on or off while running ramps its contribution over this time (0: a step); "
          "the scheduled switch-on at the enable time stays a step, as in the paper", group=LOW_POWER),
    Param("kg", "V/(A·s)", 0.0, 5000.0,
          "integral positive feedback gain k_g (Table 1; stable 0…934 per Fig. 4)", group=LOW_POWER, step=1.0, log=True),
    Param("krc", "V/A", 0.0, 5.0, "repetitive controller gain k_rc (Table 1)", group=LOW_POWER, step=0.01, log=True),
    Param("omega_L_rad_s", "rad/s", 100.0, 100000.0,
          "cut-off ω_L of the low-pass F_L(s) inside the delay loop (eq. 9, Table 1)", group=LOW_POWER),
    Param("kop", "", 0.01, 1.0, "pole factor k_op of the phase lead C_f(s) (eq. 10; the paper: 0.1)",
          group=LOW_POWER),
    # --- notch on the controller output (bearing/notch.py; not in the paper) ---------------------
    Param("enable_notch", "", kind="bool", group=NOTCH,
          help="notch filter on the controller output (bumpless on/off, fades over 20 ms)"),
    Param("notch_hz", "Hz", 10.0, 5000.0, "centre frequency of the notch when it does not track the speed",
          group=NOTCH, step=1.0),
    Param("notch_track_order", "", 0.0, 10.0,
          "0: centre at notch_hz; k > 0: centre at k × speed_hz (follows the rotor)", group=NOTCH, step=1.0),
    Param("notch_width_hz", "Hz", 1.0, 2000.0, "width B of the notch, ζ_p = B/(2·f₀)", group=NOTCH, step=1.0),
    Param("notch_depth_db", "dB", 0.0, 80.0, "attenuation of the notch at its centre", group=NOTCH, step=0.5),
    # --- disturbance, eq. 1 and 3 ---------------------------------------------------------------
    Param("speed_hz", "Hz", 10.0, 400.0, "rotor speed Ω/2π (Table 1: 200 Hz)", group=DISTURBANCE, step=0.5),
    Param("unbalance_um", "µm", 0.0, 100.0,
          "mass-centre eccentricity ε (eq. 1; not in the paper, calibrated: docs/models.md)",
          group=DISTURBANCE, step=0.01),
    Param("unbalance_phase_deg", "deg", -180.0, 180.0, "unbalance phase χ (eq. 1)", group=DISTURBANCE),
    Param("runout1_um", "µm", 0.0, 50.0, "sensor runout at 1× speed, x_r1 (eq. 3)", group=DISTURBANCE),
    Param("runout1_phase_deg", "deg", -180.0, 180.0, "phase α_r1 of the 1× runout (eq. 3)", group=DISTURBANCE),
    Param("runout2_um", "µm", 0.0, 50.0, "sensor runout at 2× speed, x_r2 (eq. 3)", group=DISTURBANCE),
    Param("runout2_phase_deg", "deg", -180.0, 180.0, "phase α_r2 of the 2× runout (eq. 3)", group=DISTURBANCE),
    Param("runout3_um", "µm", 0.0, 50.0, "sensor runout at 3× speed, x_r3 (eq. 3)", group=DISTURBANCE),
    Param("runout3_phase_deg", "deg", -180.0, 180.0, "phase α_r3 of the 3× runout (eq. 3)", group=DISTURBANCE),
    # --- physical limits ------------------------------------------------------------------
    Param("current_limit_A", "A", 0.05, 20.0, "amplifier output current limit (not in the paper)", group=LIMITS),
    Param("clearance_um", "µm", 70.0, 2000.0,
          "radial clearance of the backup bearing; beyond it the rotor touches down (not in the paper)",
          group=LIMITS),
    Param("contact_stiffness_N_per_m", "N/m", 1e5, 1e9, "backup-bearing contact stiffness", group=LIMITS),
    Param("contact_damping_N_s_per_m", "N·s/m", 0.0, 1e5, "backup-bearing contact damping", group=LIMITS),
    Param("contact_friction", "", 0.0, 1.0,
          "Coulomb friction coefficient between rotor and backup bearing (acts on the whirl)", group=LIMITS),
    Param("liftoff_logic", "", kind="bool", group=LIMITS,
          help="touchdown/levitation state machine with anti-windup: the integrators hold while the amplifier "
               "clips or the rotor is in contact and restart from the PID-only levitation state at a touchdown; "
               "C_g and RC switch off until the rotor has levitated for the hold time, and RC runs only with "
               "C_g (docs/models.md)"),
    Param("liftoff_hold_s", "s", 0.0, 5.0,
          "time the rotor must levitate after a touchdown before C_g and RC ramp back in", group=LIMITS),
    # --- power model (docs/models.md) ----------------------------------------------------------
    Param("bus_voltage_V", "V", 5.0, 100.0, "supply bus voltage (the paper: 28 V)", group=POWER),
    Param("coil_resistance_ohm", "Ω", 0.01, 100.0,
          "effective resistance per coil channel (copper + bridge), calibrated to 0.49 → 0.24 A", group=POWER),
    Param("base_power_W", "W", 0.0, 200.0,
          "power drawn independent of coil current (electronics, sensors, bridge bias)", group=POWER),
    # --- simulation ----------------------------------------------------------------------------
    Param("sample_rate_hz", "Hz", 2000.0, 50000.0, "controller sample rate (the DSP's; default 20 kHz)",
          group=SIM, live=False),
    Param("compute_delay_samples", "samples", 0, 1, kind="int", group=SIM, live=False,
          help="computation delay of the controller: 0 = output at the sampling instant, 1 = one sample later"),
    Param("duration_s", "s", 0.001, 600.0, "length of the headless scenario", group=SIM, live=False),
    Param("warmup_s", "s", 0.0, 10.0,
          "PID-only run before t = 0 so the scenario starts at the PID-only steady state", group=SIM, live=False),
), reference="xu2017")

#: What people read on the dashboard: (the paper's symbol, a few plain words) per parameter;
#: ``Param.label`` makes "k_g · current-integral feedback gain [V/(A·s)]" of it.
LABELS = {
    "mass_kg": ("m", "rotor mass"),
    "current_stiffness_N_per_A": ("k_i", "current stiffness"),
    "position_stiffness_N_per_m": ("k_x", "negative position stiffness"),
    "sensor_gain_V_per_m": ("k_s", "sensor gain"),
    "amp_gain_A_per_V": ("k_w", "amplifier gain"),
    "amp_bandwidth_rad_s": ("ω_w", "amplifier bandwidth"),
    "kp": ("k_p", "proportional gain"),
    "ki": ("k_I", "integral gain"),
    "kd": ("k_D", "derivative gain"),
    "kd_filter_hz": ("", "derivative filter cut-off"),
    "enable_cg": ("C_g", "current-integral feedback on"),
    "enable_rc": ("RC", "repetitive control on"),
    "enable_at_s": ("", "switch-on time of the low-power parts"),
    "kg": ("k_g", "current-integral feedback gain"),
    "krc": ("k_rc", "repetitive control gain"),
    "omega_L_rad_s": ("ω_L", "repetitive-loop low-pass cut-off"),
    "kop": ("k_op", "phase-lead pole factor"),
    "enable_notch": ("N", "notch filter on"),
    "notch_hz": ("f₀", "notch centre (fixed)"),
    "notch_track_order": ("", "notch centre as a multiple of the speed (0: fixed)"),
    "notch_width_hz": ("B", "notch width"),
    "notch_depth_db": ("", "notch depth at its centre"),
    "speed_hz": ("Ω/2π", "rotor speed"),
    "unbalance_um": ("ε", "unbalance (mass-centre offset)"),
    "unbalance_phase_deg": ("χ", "unbalance phase"),
    "runout1_um": ("x_r1", "sensor runout at 1× speed"),
    "runout1_phase_deg": ("α_r1", "phase of the 1× runout"),
    "runout2_um": ("x_r2", "sensor runout at 2× speed"),
    "runout2_phase_deg": ("α_r2", "phase of the 2× runout"),
    "runout3_um": ("x_r3", "sensor runout at 3× speed"),
    "runout3_phase_deg": ("α_r3", "phase of the 3× runout"),
    "current_limit_A": ("", "amplifier current limit"),
    "clearance_um": ("", "backup-bearing clearance"),
    "contact_stiffness_N_per_m": ("", "backup-bearing contact stiffness"),
    "contact_damping_N_s_per_m": ("", "backup-bearing contact damping"),
    "liftoff_logic": ("", "lift-off logic (anti-windup, touchdown state machine)"),
    "liftoff_hold_s": ("", "levitation time before C_g and RC return"),
    "switch_ramp_s": ("", "switching ramp of C_g and RC"),
    "contact_friction": ("μ", "backup-bearing friction coefficient"),
    "bus_voltage_V": ("", "supply bus voltage"),
    "coil_resistance_ohm": ("R", "coil channel resistance"),
    "base_power_W": ("", "base power (electronics)"),
    "sample_rate_hz": ("", "controller sample rate"),
    "compute_delay_samples": ("", "computation delay"),
    "duration_s": ("", "scenario length"),
    "warmup_s": ("", "PID-only warm-up before t = 0"),
}
SPACE = SPACE.labelled(LABELS)
