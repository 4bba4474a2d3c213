"""The ``maglev analyze`` report of the Xu 2017 bearing (assembles the other modules of this package)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ...bearing import chain
from ..common import mode_table, progress, stable_interval
from . import attenuation, loops, margins, ranges, root_locus, speed_sweep
from .verdict import verdict

#: modes listed per loop (slowest-decaying first); the sampled RC loop has ~100
MODES_LISTED = 12
#: Xu 2017 Fig. 4: the loop PID + C_g is stable for 0 < k_g < 934 (also the report's claim table)
KG_HIGH_FIG4 = 934.0


def _poles(v: dict) -> dict:
    out: dict[str, Any] = {}
    configs = {"pid": chain.enabled(v, off=("cg", "rc")), "pid_cg": chain.enabled(v, on=("cg",), off=("rc",)),
               "pid_cg_rc": chain.enabled(v, on=("cg", "rc"))}
    for name, enabled in configs.items():
        entry: dict[str, Any] = {}
        rc = "rc" in enabled
        if not rc:
            for der in (loops.IDEAL, loops.FILTERED):
                lp = loops.continuous_loop(v, enabled, der)
                entry[f"continuous_{der}"] = mode_table(lp.poles())
        lp = loops.sampled_loop(v, enabled)
        p = lp.poles()
        dc = None
        if rc:
            p, dc = loops.split_dc_mode(p, True)
        entry["sampled"] = mode_table(p, lp.dt, limit=MODES_LISTED)
        entry["sampled_pole_count"] = int(lp.sys.nstates)
        if rc:
            entry["sampled_dc_mode"] = ("z = 1 (C_g and the repetitive internal model both integrate DC; "
                                        "their split of the DC voltage is a constant, not a growth)"
                                        if dc is not None else None)
            entry["note"] = ("continuous loop with e^(-T_p s) is infinite-dimensional: its stability is "
                             "tested by the argument principle (ranges.krc.continuous)")
        out[name] = entry
    return out


def _stable(v: dict) -> bool:
    enabled = chain.enabled(v)
    if "rc" in enabled and "cg" not in enabled:
        return False
    return loops.stability_abscissa(loops.sampled_loop(v, enabled)) < 0


def stable_ranges(v: dict) -> dict:
    """The report's ``ranges``: k_g and k_rc in every model (:func:`.ranges.all_ranges`) and,
    with repetitive control on, the k_g range of the full loop (``sampled_with_rc``, for
    comparison with Fig. 4's loop). Shared with ``maglev report``."""
    progress("stable ranges of k_g and k_rc (4 models each)")
    rng = ranges.all_ranges(v)
    if v["enable_rc"]:
        progress("k_g range of the full loop with RC")
        rng["kg"]["sampled_with_rc"] = stable_interval(
            lambda k: loops.stability_abscissa(loops.sampled_loop(v, chain.enabled(v, on=("cg", "rc")), kg=k)),
            float(v["kg"]), ranges.kg_grid(v))
    return rng


def report(v: dict, plots_dir: Path | None) -> dict:
    rng = stable_ranges(v)
    progress("RC speed sweep")
    sweep = speed_sweep.sweep(v)
    progress("poles, margins, attenuation, locus")
    out: dict[str, Any] = {
        "stable": _stable(v),
        "verdict": verdict(v, forecast=False),   # the one verdict, as the dashboard's badge and the scenario report
        "poles": _poles(v),
        "ranges": rng,
        "paper": {"kg_high_fig4": KG_HIGH_FIG4,
                  "kg_high_continuous_error_pct": (100.0 * (rng["kg"]["continuous"][1] / KG_HIGH_FIG4 - 1.0)
                                                   if rng["kg"]["continuous"] else None)},
        "margins": margins.margins(v, sampled=True),
        "margins_continuous": margins.margins(v, sampled=False),
        "margins_without_rc": margins.margins(v, sampled=True, enabled=chain.enabled(v, off=("rc",))),
        "attenuation": {
            "mx_at_harmonics_continuous": attenuation.at_harmonics(v, sampled=False),
            "mx_at_harmonics_sampled": attenuation.at_harmonics(v, sampled=True),
            "regeneration_continuous": attenuation.regeneration_test(v, sampled=False),
            "regeneration_sampled": attenuation.regeneration_test(v, sampled=True),
        },
        "rc_stable_speed_hz": sweep["bands_hz"],
        "root_locus_kg": _locus_summary(v),
    }
    if plots_dir is not None:
        from . import plots

        progress(f"figures into {plots_dir}")
        out["plots"] = plots.bearing_plots(v, plots_dir)
    return out


def _locus_summary(v: dict) -> dict:
    loc = root_locus.kg_root_locus(v, model="continuous")
    re = np.asarray(loc["poles_real"])
    return {"model": loc["model"], "kg_min": loc["kg"][0], "kg_max": loc["kg"][-1], "points": len(loc["kg"]),
            "unstable_from_kg": loc["unstable_from_kg"],
            "max_real_at_current_kg": max(p[0] for p in loc["current_poles"]),
            "max_real_over_locus": float(re.max())}
