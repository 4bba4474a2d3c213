"""Scenarios of the whole rotor: ``steady`` (the xu2017 scenario on 4 DOF) and ``run-up``.

steady: as ``bearing.scenario`` (PID-only steady state, low-power parts on at enable_at_s),
metrics from bearing A's x channel by the bearing's own window metrics, plus every channel.

run-up: from enable_at_s the speed ramps from runup_start_hz to runup_top_hz and back
(runup_rate_hz_s); the repetitive delay is retuned every sample and its output faded in
only inside its stable speed band (``analysis.bearing.speed_sweep``, the cylindrical loop = the
bearing's), out elsewhere. The report holds the 1× response vs speed (displacement and
current at each bearing, from the run by synchronous demodulation) beside the linear
prediction of the Campbell model (``analysis.rotor.response``).
"""

from __future__ import annotations

from typing import Any, Mapping


from .. import metrics
from ..bearing import scenario as bearing_scenario
from ..simulator import Traces
from .simulator import Simulator

WINDOW_S = bearing_scenario.WINDOW_S
CHANNELS = ("ax", "ay", "bx", "by")


def _bearing_view(tr: Traces, bearing: str = "a") -> Traces:
    """The bearing scenario's trace names for channel ``bearing``-x, so its metrics apply unchanged."""
    return {**tr, "ix_A": tr[f"i_{bearing}x_A"], "x_um": tr[f"x_{bearing}_um"]}


def run_steady(v: dict) -> tuple[Traces, dict]:
    """The bearing's scenario and report (``bearing.scenario.run_split``, ``window_report``, on
    bearing A's x channel) on the whole rotor. Its linear verdict is the single-axis loop's, so it
    is not used here: "stable" is the simulation's (no touchdown, no clipping at the end, no
    growing envelope at either bearing); the rotor's own linear stability is
    ``maglev analyze xu2017-rotor``."""
    sim = Simulator(v)
    tr, n, sat_end = bearing_scenario.run_split(sim, v["duration_s"])
    status = sim.status()
    trends = {b: bearing_scenario.trend(_bearing_view(tr, b), v["speed_hz"], v["enable_at_s"]) for b in ("a", "b")}
    growing = any(t["growing"] for t in trends.values())
    stable = bearing_scenario.is_stable(None, status["touchdown"], sat_end, growing)
    report = bearing_scenario.window_report(_bearing_view(tr), v, status, n, sim.dt_s, stable, trend=trends)
    t_end = float(tr["t_s"][-1]) + sim.dt_s
    last = metrics.window(tr["t_s"], t_end - WINDOW_S, t_end)
    report["metrics"]["channels_after"] = {c: {"pp_current_A": metrics.peak_to_peak(tr[f"i_{c}_A"][last]),
                                               "dc_current_A": metrics.dc(tr[f"i_{c}_A"][last])} for c in CHANNELS}
    return tr, report


def run_scenario(values: Mapping[str, Any], duration_s: float | None = None) -> tuple[Traces, dict]:
    v = dict(values)
    if v["scenario"] == "run-up":
        from .runup import run_runup

        return run_runup(v, duration_s)
    if duration_s is not None:
        v["duration_s"] = duration_s
    return run_steady(v)
