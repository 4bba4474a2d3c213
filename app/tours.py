"""The guided tours: a few steps per machine — what to switch, what to watch, what the paper found."""

from __future__ import annotations

from .panels import TourStep

BEARING = [
    TourStep("PID only",
             "Untick **enable_cg** and **enable_rc**, press **reset**. Watch *Coil current*: a DC "
             "level of ≈ 0.25 A carries gravity (√2/2·G / 2k_i) and the ripple is ≈ 0.36 A p-p — "
             "Xu 2017, Fig. 7 before 0.1 s. The *spectrum* shows the speed harmonics 200, 400, 600 Hz."),
    TourStep("Current integral positive feedback",
             "Tick **enable_cg** (k_g = 500). The DC current goes to zero: the rotor drifts to "
             "≈ 60 µm off-centre (*orbit*, *displacement*) where the permanent magnets carry the "
             "weight. *Supply power* drops (paper: 0.49 → 0.24 A at 28 V, −7 W)."),
    TourStep("Repetitive control",
             "Tick **enable_rc** (k_rc = 0.8). The speed harmonics vanish from the *spectrum* and the "
             "p-p current falls by more than 88 % (paper: 0.36 → 0.017 A simulated, 0.042 A measured)."),
    TourStep("Change the speed",
             "Move **speed_hz**. The repetitive controller retunes its delay to the new period "
             "(eq. 14, fractional) at once; the harmonics follow and are cancelled again."),
    TourStep("Too much k_g",
             "Drag **kg** above ≈ 934 (Fig. 4: the root locus leaves the left half-plane). The rotor "
             "runs away and touches down on the backup bearing (red). Press **reset to paper values**."),
]

TABLE = [
    TourStep("Lift-off",
             "Press **step**: the set-point jumps by step_mm (the paper's lift-off). Watch *heave z*: "
             "Hu 2009 reports ≈ 6 % overshoot and ≈ 0.1 s rise; the figures beside the plots measure it."),
    TourStep("The push",
             "Press **push**: a downward force pulse at the push point displaces the table ≈ 0.2 mm. "
             "It returns and stays suspended; the four coil currents show the effort."),
    TourStep("Fuzzy or fixed PID",
             "Switch **controller** between pid and fuzzy-pid, repeat step and push. Compare overshoot "
             "and recovery; add **payload_kg** (applies at reset) to see which copes better."),
    TourStep("Decoupling",
             "Set **pair1_strength_pct** to ±20 and untick **decoupling**: a heave step now also "
             "rolls and pitches the table (*α, β* plot). With decoupling on, the three loops stay "
             "nearly independent — exact only for identical pairs."),
]
