"""Linear analysis of the whole rotor (``maglev analyze xu2017-rotor``).

``closed_loop`` the sampled 4-DOF loop as the rotor kernel runs it; ``repetitive_loop`` its
stability with the repetitive controller (argument principle, no delay-line states);
``campbell`` modes vs speed, whirl direction, unstable stretches (RC as switched), stability
boundary, the RC's stable speed bands; ``response`` the 1× unbalance/runout response;
``plots`` the Campbell figure.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...rotor import model
from . import campbell, closed_loop


def _set_speed_stability(v: dict) -> dict:
    """The loop at the set speed with every block as switched (repetitive included: its count,
    :mod:`.repetitive_loop`, not the dense eigenvalues of its ≈ 436 states)."""
    row = campbell.modes_at(v, float(v["speed_hz"]))
    loop = closed_loop.build(v, rc=False)
    n_rc = 4 * (math.floor(row["rc_delay_samples"]) + 4) if row["rc"] else 0
    out = {"stable": row["stable"], "max_abs_z": row["max_abs_z"], "max_abs_z_of": row["max_abs_z_of"],
           "unstable_poles": row["unstable_poles"],
           "states": int(loop.a.shape[0]) + n_rc, "blocks": campbell.blocks_label(v)}
    if "note" in row:
        out["note"] = row["note"]
    return out


#: what the equivalent-bearing figures are (they are not the loop's modes)
EQUIVALENT_WHAT = ("undamped rigid-rotor frequencies at rest on springs of the PID's low-frequency stiffness per "
                   "bearing (k = k_i·k_w·k_s·k_p − k_x), a textbook reduction for the closed-form tests; the "
                   "loop's own modes are loop_modes_at_rest and the Campbell diagram")


def _loop_modes_at_rest(v: dict) -> list[dict]:
    """The sampled loop's rotor modes at 0 Hz without RC (frequency, damping ratio, shape)."""
    row = campbell.modes_at(v, 0.0, rc=False)
    seen = []
    for m in row["modes"]:
        if m["freq_hz"] < 1.0:
            continue
        item = {"shape": m["shape"], "freq_hz": m["freq_hz"], "damping": m["damping"]}
        if not any(x["shape"] == item["shape"] and abs(x["freq_hz"] - item["freq_hz"]) < 1e-6 for x in seen):
            seen.append(item)      # at rest forward and backward whirl coincide
    return seen


def report(v: dict, plots_dir: Path | None) -> dict:
    camp = campbell.campbell(v)
    at_speed = _set_speed_stability(v)
    boundaries = {}
    for name, cg, cross in (("pid", False, False), ("pid_cg", True, False),
                            ("pid_cross", False, True), ("pid_cg_cross", True, True)):
        b = campbell.stability_boundary_hz(dict(v, enable_cg=cg), cross=cross)
        boundaries[name] = b
    k, c = model.equivalent_stiffness(v)
    za, zb = model.positions(v, "bearing")
    out = {
        "stable": at_speed["stable"],
        "at_set_speed": at_speed,
        "inertia": {"polar_kg_m2": v["polar_inertia_kg_m2"], "transverse_kg_m2": v["transverse_inertia_kg_m2"],
                    "ratio_jp_jt": v["polar_inertia_kg_m2"] / v["transverse_inertia_kg_m2"]},
        "equivalent_bearing": {"what": EQUIVALENT_WHAT, "stiffness_N_per_m": k, "damping_N_s_per_m": c,
                               **model.rigid_frequencies_hz(v["mass_kg"], v["transverse_inertia_kg_m2"],
                                                            v["polar_inertia_kg_m2"], k, k, za, zb, 0.0)},
        "loop_modes_at_rest": _loop_modes_at_rest(v),
        "stability_boundary_hz": boundaries,
        "rc_stable_bands_hz": campbell.rc_speed_bands(v) if bool(v["enable_rc"]) else [],
        "gimbal_bearing_load_N": model.gimbal_bearing_load_N(v),
        "campbell": camp,
    }
    if plots_dir is not None:
        from .plots import campbell_figure, runup_figure

        out["plots"] = {"campbell": campbell_figure(v, camp, plots_dir / "campbell.png")}
        cross_on = dict(v, enable_cross=True)
        out["plots"]["campbell_cross"] = campbell_figure(cross_on, campbell.campbell(cross_on),
                                                         plots_dir / "campbell_cross_feedback.png")
        no_cross = dict(v, enable_cross=False)
        out["plots"]["campbell_no_cross"] = campbell_figure(no_cross, campbell.campbell(no_cross),
                                                            plots_dir / "campbell_no_cross_feedback.png")
        if v["scenario"] == "run-up":     # the run-up's 1× response beside the prediction (simulates)
            from ...rotor.runup import run_runup

            _, run = run_runup(dict(v))
            out["plots"]["runup"] = runup_figure(run, plots_dir / "runup_1x.png")
    return out
