"""The guided tours: a few steps per machine — what to switch, what to watch, what the paper found.

Each step's *apply* button sets exactly the step's ``settings`` (and presses its ``actions``)
through the same controls a user moves. Every figure in a step's text is what the simulator
does, checked step by step from the paper values by tests/test_tour.py; where the paper
differs, the text says so.
"""

from __future__ import annotations

from .panels import TourStep

BEARING = [
    TourStep("PID only",
             "C_g and RC off (they ramp out over the switching ramp, 0.5 s, without touching down). Watch *Coil "
             "current*: a DC level of ≈ 0.25 A carries gravity (√2/2·G / 2k_i) and the ripple is "
             "≈ 0.36 A p-p — Xu 2017, Fig. 7 before 0.1 s. The *spectrum* shows the speed harmonics "
             "200, 400, 600 Hz.",
             settings=(("enable_cg", False), ("enable_rc", False)), watch_s=2.0),
    TourStep("Current integral positive feedback",
             "C_g on (k_g = 500). The DC current goes to zero: the rotor moves to ≈ 60 µm off-centre "
             "on each axis (*orbit*, *displacement*) where the permanent magnets carry the weight. "
             "The supply current drops from ≈ 0.49 A to ≈ 0.29 A (the paper's 0.24 A needs RC too, "
             "next step).",
             settings=(("enable_cg", True),), watch_s=2.0),
    TourStep("Repetitive control",
             "RC on (k_rc = 0.8). The speed harmonics of the current fall by ≈ 29 dB (1×), 17 dB (2×) "
             "and 11 dB (3×) in the *spectrum*, the p-p current by more than 88 % (0.36 → ≈ 0.03 A; "
             "paper: 0.017 A simulated, 0.042 A measured) and the supply current to ≈ 0.24 A.",
             settings=(("enable_rc", True),), watch_s=2.0),
    TourStep("Change the speed",
             "Speed 300 Hz. The repetitive controller retunes its delay to the new period (eq. 14, "
             "fractional) at once; the harmonics follow and stay cancelled: the p-p current stays "
             "below 0.1 A.",
             settings=(("speed_hz", 300.0),), watch_s=2.0),
    TourStep("Too much k_g",
             "Back to 200 Hz and k_g = 1500. With RC on, the loop as simulated is stable up to "
             "k_g ≈ 1392 (without RC only to ≈ 914, Fig. 4's 934 in continuous time): at 1500 a "
             "≈ 61 Hz mode grows and the rotor touches down on the backup bearing within 1 s "
             "(red). The badge says so before it happens.",
             settings=(("speed_hz", 200.0), ("kg", 1500.0)), watch_s=1.5),
    TourStep("Lift-off",
             "k_g back to 500. The lift-off logic held the integrators while in contact; now the "
             "rotor lifts off by itself, C_g and RC ramp back in after 0.2 s of levitation, and it "
             "settles within 1 s — no reset needed. The banner turns into \"touched down for … s at "
             "t = … s, levitating again\" and clears after 2 s.",
             settings=(("kg", 500.0),), watch_s=1.5),
]

TABLE = [
    TourStep("Lift-off",
             "Press **step**: the set-point jumps by the *set-point step* (0.5 mm, the paper's lift-off). "
             "Watch *heave z*: "
             "Hu 2009 reports ≈ 6 % overshoot and ≈ 0.1 s rise; the fuzzy PID here overshoots ≈ 5 % "
             "and rises in ≈ 0.1 s (the figures beside the plots measure it).",
             actions=("step",), watch_s=1.0),
    TourStep("The push",
             "Press **push**: a downward force pulse at the push point displaces the table ≈ 0.2 mm. "
             "It returns and stays suspended; the four coil currents show the effort.",
             actions=("push",), watch_s=1.0),
    TourStep("Push at a corner",
             "The push point moved to a corner (x = 40 mm, y = 30 mm), then **push**: now the pulse also "
             "turns the table, by ≈ 4 mrad in roll and in pitch (*α, β* plot, for the second the push stays in "
             "its window; the figures beside the plots keep it: *push: peak tilt*). The roll and pitch loops level the table again within ≈ 0.1 s, while heave recovers "
             "as after the centre push. (In 3D the tilt lasts a few frames at 1×: set *simulation speed* to "
             "0.1× and push again to see it.)",
             settings=(("push_x_mm", 40.0), ("push_y_mm", 30.0)), actions=("push",), watch_s=1.0),
    TourStep("Fuzzy or fixed PID",
             "The fixed PID with the same base gains, a **reset** (the table back at the lowered set-point "
             "where a run starts) and the same lift-off step: it overshoots more (≈ 11 % against the fuzzy "
             "PID's ≈ 5 %). Try **push** too, and *payload at the centre* (applies at reset).",
             settings=(("controller", "pid"),), actions=("step",), watch_s=1.0, reset=True),
    TourStep("Decoupling — a small effect",
             "Pair 1 20 % stronger and decoupling off (four corner loops, one per magnet pair). The switch "
             "itself tilts the table by ≈ 1 mrad for a moment: the stronger pair pulls harder at once, and "
             "the loops level it within ≈ 0.3 s. Then press **step**: heave now leaks into tilt, but very "
             "little — α and β stay below ≈ 0.01 mrad, less than 0.5 µm at the table's edge against the "
             "500 µm step (to compare, *hold as reference* after that step, switch decoupling on, step "
             "twice). With decoupling on and another step it is about as small (≈ 0.006 mrad). Both designs hold the tilt this tightly because stiff "
             "loops correct one pair's force error within milliseconds; what the decoupling of eq. 16–22 "
             "buys is tuning z, α and β separately, not a smaller tilt (docs/table.md).",
             settings=(("pair1_strength_pct", 20.0), ("decoupling", False)), watch_s=1.0),
]

ROTOR = [
    TourStep("The whole rotor",
             "Xu 2017's rotor as a rigid body in bearings A and B: the machine description's steel shaft and "
             "flywheel (15.7 kg, J_p/J_t = 1.40), the sensors where drawn (28 mm inboard) with their signals "
             "mapped to the bearing planes, 200 Hz, the paper's PID, C_g and RC on each of the four channels, "
             "and gyroscopic cross-feedback (velocity c_v = 0.6, displacement k_d = −10 N·m·s/rad). Both orbits (3D insets above each bearing, and the "
             "plots) sit ≈ 60 µm off-centre where C_g puts them; the p-p current is ≈ 0.04 A and the supply "
             "current ≈ 0.24 A. The *Campbell diagram* (every block as switched, RC included) shades the speeds "
             "below ≈ 140 Hz and above ≈ 290 Hz: 200 Hz lies inside RC's stable band (144–286 Hz).",
             settings=(("enable_cross", True),), watch_s=2.0),
    TourStep("Gimbal the wheel",
             "Gimbal rate 2.86 deg/s (0.05 rad/s): the bearings must react the gyroscopic moment "
             "J_p·Ω·ω_g ≈ 6.4 N·m, ≈ ±25 N each. C_g keeps the DC currents at zero, so the rotor tilts "
             "instead: x at bearing A moves from ≈ 60 to ≈ 88 µm, at B to ≈ 33 µm (≈ 210 µrad) — watch the "
             "two orbits part, and the rotor tilt in 3D.",
             settings=(("gimbal_rate_deg_s", 2.86),), watch_s=2.0),
    TourStep("PID + C_g, no cross-feedback, at 100 Hz",
             "Gimbal back to 0, RC and cross-feedback off, 100 Hz, no reset: RC ramps out over 0.5 s "
             "(bumpless, as in the bearing), and the gimbal moment that stops at once swings the rotor onto "
             "backup bearing A for a moment (the backup bearings sit 45 mm outboard of the actuators, where "
             "a tilt moves the shaft 1.35× as far). Then the loop holds (p-p current ≈ 0.36 A), but the "
             "*Campbell diagram* shades the speeds from ≈ 120 Hz: the backward conical whirl (precession) "
             "turns unstable at 118 Hz.",
             settings=(("gimbal_rate_deg_s", 0.0), ("enable_rc", False), ("enable_cross", False),
                       ("speed_hz", 100.0)), watch_s=2.0),
    TourStep("Spin up to the paper's 200 Hz",
             "Speed 200 Hz: the green marker is in the shaded stretch. The precession (≈ 31 Hz) grows at "
             "≈ 50 /s and within 0.15 s swings the rotor out onto its backup bearings: repeated touches (the "
             "backup rings flash red in 3D, the banner says *touched down*), the orbits swinging out to the "
             "clearance circle; the lift-off logic catches it each time, but it does not settle. Table 1's "
             "PID + C_g does not hold this steel rotor at the paper's speed.",
             settings=(("speed_hz", 200.0),), watch_s=1.0),
    TourStep("Cross-feedback fixes it",
             "Cross-feedback on (c_v = 0.6 of J_p·Ω times the other plane's tilt rate, and k_d·Ω times its "
             "tilt): the rotor lifts off at once and settles at 200 Hz (p-p current ≈ 0.4 A); the *Campbell "
             "diagram* shades no speed: PID + C_g + cross-feedback holds from 0 to 400 Hz (with c_v alone "
             "only to 218 Hz).",
             settings=(("enable_cross", True),), watch_s=1.5),
    TourStep("RC on: the paper's figures",
             "RC on: the p-p current falls back to ≈ 0.04 A and the supply current to ≈ 0.24 A, and the "
             "stable speeds narrow to RC's band, 144–286 Hz (the steady scenario holds RC off outside it, "
             "where PID + C_g + cross-feedback holds alone). Without cross-feedback this RC (k_rc = 0.8) "
             "would be stable only for 187–357 Hz on the whole rotor (docs/rotor.md).",
             settings=(("enable_rc", True),), watch_s=2.0),
]
