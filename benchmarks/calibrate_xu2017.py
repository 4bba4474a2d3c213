"""How the xu2017 preset's unstated values were chosen; re-derives them from the model.

1. Disturbance. The paper gives no ε, χ or runout. We fix a shape — unbalance ε and
   runout x_r1 : x_r2 : x_r3 in the ratio 2 : 4 : 1 : 0.4 µm, with the phases in the preset —
   and scale it by the one factor that makes the PID-only peak-to-peak X coil current
   0.36 A at 200 Hz (paper Fig. 7). The loop is linear there, so one scale factor suffices.
2. Power. With P = P0 + R·Σ i² over four channels, R is set so that the simulated fall in
   Σ⟨i²⟩ accounts for the paper's 7 W (0.49 A → 0.24 A at 28 V), and P0 so that the
   low-power state draws 0.24 A.

Run: ``python benchmarks/calibrate_xu2017.py`` — prints the derived values beside the preset's.
"""

from __future__ import annotations

import numpy as np

from maglev_core import metrics
from maglev_core.bearing import run_scenario
from maglev_core.presets import load_preset

SHAPE_UM = {"unbalance_um": 2.0, "runout1_um": 4.0, "runout2_um": 1.0, "runout3_um": 0.4}
PAPER_PP_A = 0.36
PAPER_SUPPLY_A = (0.49, 0.24)


def main() -> None:
    preset = load_preset("xu2017").values
    v = dict(preset, **SHAPE_UM)
    tr, rep = run_scenario(v)
    scale = PAPER_PP_A / rep["metrics"]["before"]["pp_current_A"]
    print(f"PID-only p-p with the unscaled shape: {rep['metrics']['before']['pp_current_A']:.4f} A "
          f"-> scale factor {scale:.4f}")
    for name, val in SHAPE_UM.items():
        print(f"  {name:<14} derived {val * scale:7.3f} µm   preset {preset[name]:7.3f} µm")

    tr, rep = run_scenario(preset)
    t_on, t_end = preset["enable_at_s"], float(tr["t_s"][-1])
    sq = np.square(tr["ix_A"]) + np.square(tr["iy_A"])  # per bearing; ×2 for the two bearings
    s_before = 2 * float(np.mean(sq[metrics.window(tr["t_s"], t_on - 0.05, t_on)]))
    s_after = 2 * float(np.mean(sq[metrics.window(tr["t_s"], t_end - 0.05, t_end + 1)]))
    vbus = preset["bus_voltage_V"]
    drop_w = (PAPER_SUPPLY_A[0] - PAPER_SUPPLY_A[1]) * vbus
    r = drop_w / (s_before - s_after)
    p0 = PAPER_SUPPLY_A[1] * vbus - r * s_after
    print(f"Σ<i²> over 4 channels: PID only {s_before:.5f} A², low power {s_after:.6f} A²")
    print(f"  coil_resistance_ohm derived {r:7.3f} Ω   preset {preset['coil_resistance_ohm']:7.3f} Ω")
    print(f"  base_power_W        derived {p0:7.3f} W   preset {preset['base_power_W']:7.3f} W")
    m = rep["metrics"]
    print(f"with the preset: supply {m['before']['supply_current_A']:.3f} A -> {m['after']['supply_current_A']:.3f} A, "
          f"saved {m['power_saved_W']:.2f} W; p-p {m['before']['pp_current_A']:.4f} -> {m['after']['pp_current_A']:.4f} A")


if __name__ == "__main__":
    main()
