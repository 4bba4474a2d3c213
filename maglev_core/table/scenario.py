"""The scripted ``hu2009`` scenario, headless: set-point step (lift-off), then a downward push.

Timeline (t = 0 after ``warmup_s`` at the lowered set-point −step_mm): at ``step_time_s`` the
set-point steps to the nominal gap (Fig. 4); at ``push_time_s`` a downward force pulse of
``push_force_N`` for ``push_duration_s`` pushes the table (Fig. 6–7); the run ends at
``duration_s``. The report's figures are computed here from the traces (maglev_core.metrics);
nothing is tabulated.

Definitions (docs/table.md): step figures on heave z against the set-point, in % of the step;
push figures on heave against the set-point: ``peak_mm`` the largest |z − r|, ``recovery_time_s``
from the push until |z − r| stays within ``RECOVERY_BAND_MM``; roll/pitch sub-blocks give the
cross-coupled excursions. ``stable``: not diverged, no stop touched in the last quarter of the
run, the last ``TAIL_S`` of heave within ``STABLE_PP_MM`` peak-to-peak, and final heave and
corner-equivalent roll/pitch errors under ``STABLE_ERR_MM``.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from .. import metrics
from ..simulator import concat_traces
from .simulator import Simulator, lumped_stiffness

RECOVERY_BAND_MM = 0.01
TAIL_S = 0.1
STABLE_PP_MM = 0.02
STABLE_ERR_MM = 0.05


def simulate(values: Mapping[str, Any], duration_s: float | None = None):
    """Run the timeline; returns (simulator, traces)."""
    sim = Simulator(values)
    v = sim.values
    end = float(duration_s if duration_s is not None else v["duration_s"])
    events = sorted([(v["step_time_s"], "step"), (v["push_time_s"], "push")])
    chunks = []
    for t_event, action in events:
        if t_event < end:
            chunks.append(sim.advance(_samples_until(sim, t_event)))
            sim.trigger(action)
    chunks.append(sim.advance(_samples_until(sim, end)))
    return sim, concat_traces([c for c in chunks if c["t_s"].size] or chunks[-1:])


def _samples_until(sim: Simulator, t: float) -> int:
    return max(0, int(round((t - sim.t_s) / sim.dt_s)))


def _axis_block(t, x, t0, t1, unit: str, lever_m: float, step_mm: float) -> dict[str, float]:
    """Peak excursion of a coupled axis (mrad) in [t0, t1), and as corner displacement / step."""
    w = metrics.window(t, t0, t1)
    seg = x[w]
    if seg.size == 0:
        return {}
    peak = float(np.max(np.abs(seg)))
    block = {f"peak_{unit}": peak, f"final_{unit}": float(np.mean(seg[-max(1, seg.size // 20):]))}
    if step_mm:
        block["coupling_pct"] = peak * 1e-3 * lever_m * 1e3 / abs(step_mm) * 100.0
    return block


def push_figures(t: np.ndarray, z_mm: np.ndarray, ref_mm: np.ndarray, t_push: float,
                 tilt_mrad: tuple[np.ndarray, np.ndarray] | None = None) -> dict[str, float]:
    """A push at ``t_push``: the largest |z − r| (``peak_mm``), the time until |z − r| stays within
    ``RECOVERY_BAND_MM`` (``recovery_time_s``) and the final error (``final_error_mm``); given
    ``tilt_mrad`` (roll, pitch), their largest |value| after the push (``peak_roll_mrad``,
    ``peak_pitch_mrad``: a corner push's tilt, gone from the plots within a second)."""
    r = metrics.recovery(t, z_mm - ref_mm, t_push, 0.0, RECOVERY_BAND_MM)
    out = {"peak_mm": r["peak"], "recovery_time_s": r["recovery_time_s"], "final_error_mm": r["final_error"]}
    if tilt_mrad is not None:
        after = t >= t_push
        for key, v in zip(("peak_roll_mrad", "peak_pitch_mrad"), tilt_mrad):
            out[key] = float(np.max(np.abs(v[after]))) if after.any() else float("nan")
    return out


def report(sim: Simulator, tr: dict[str, np.ndarray]) -> dict[str, Any]:
    v = sim.values
    t = tr["t_s"]
    z_mm, ref_mm = tr["z_um"] * 1e-3, tr["ref_um"] * 1e-3
    end = float(t[-1]) if t.size else 0.0
    a, b = v["a_mm"] * 1e-3, v["b_mm"] * 1e-3
    t_step, t_push, step = v["step_time_s"], v["push_time_s"], v["step_mm"]
    step_end = t_push if t_push > t_step else end + 1.0
    out: dict[str, Any] = {}
    if t.size and t_step <= end:
        w = metrics.window(t, 0.0, step_end)
        block = metrics.step_response(t[w], z_mm[w], t_step, -step, 0.0)
        block["roll"] = _axis_block(t, tr["roll_mrad"], t_step, step_end, "mrad", b, step)
        block["pitch"] = _axis_block(t, tr["pitch_mrad"], t_step, step_end, "mrad", a, step)
        out["step"] = block
    if t.size and t_push <= end:
        w = metrics.window(t, 0.0, end + 1.0)
        block = {**push_figures(t[w], z_mm[w], ref_mm[w], t_push),
                 "push_force_N": v["push_force_N"], "push_duration_s": v["push_duration_s"]}
        block["roll"] = _axis_block(t, tr["roll_mrad"], t_push, end + 1.0, "mrad", b, 0.0)
        block["pitch"] = _axis_block(t, tr["pitch_mrad"], t_push, end + 1.0, "mrad", a, 0.0)
        out["push"] = block
    status = sim.status()
    flags = tr["flags"].astype(int)
    tail = t >= end - TAIL_S
    last_quarter = t >= 0.75 * end
    err_tail = z_mm[tail] - ref_mm[tail]
    stable = bool(
        t.size
        and not status["diverged"]
        and not np.any(flags[last_quarter] & 1)
        and metrics.peak_to_peak(z_mm[tail]) < STABLE_PP_MM
        and abs(metrics.dc(err_tail)) < STABLE_ERR_MM
        and abs(metrics.dc(tr["roll_mrad"][tail])) * b < STABLE_ERR_MM
        and abs(metrics.dc(tr["pitch_mrad"][tail])) * a < STABLE_ERR_MM
    )
    currents = np.column_stack([tr[f"i{k}_A"] for k in range(1, 5)]) if t.size else np.zeros((0, 4))
    k_i, k_x = lumped_stiffness(v)
    return {
        "controller": v["controller"],
        "decoupling": v["decoupling"],
        "pid_form": v["pid_form"],
        "payload_kg": v["payload_kg"],
        "pair1_strength_pct": v["pair1_strength_pct"],
        "stable": stable,
        "touchdown": status["touchdown"],
        "saturated": status["saturated"],
        "diverged": status["diverged"],
        "metrics": {
            **out,
            "max_current_A": float(np.max(np.abs(currents))) if currents.size else float("nan"),
            "final_power_W": metrics.dc(tr["power_W"][tail]),
            "lumped_k_i_N_per_A": k_i,
            "lumped_k_x_N_per_m": k_x,
        },
    }


def run_scenario(values: Mapping[str, Any], duration_s: float | None = None):
    """The preset's scenario: (traces, JSON-ready report with stable, touchdown, controller, metrics)."""
    sim, traces = simulate(values, duration_s)
    return traces, report(sim, traces)
