"""Scenarios of the whole rotor: ``steady`` (the xu2017 scenario on 4 DOF) and ``run-up``.

steady: as ``bearing.scenario`` (PID-only steady state, low-power parts on at enable_at_s),
metrics from bearing A's x channel by the bearing's own window metrics, plus every channel.
"stable" is the simulation's: no touchdown, no clipping at the end, and no coordinate of the
rotor's motion growing (:func:`trend`: the bearing's envelope trend, ``bearing.scenario.
growth_rates``, of x and y at both bearings, the centre's shift and the tilt), so a growing
conical whirl is caught even where it hides under the cylindrical 1× response at the bearings.
The coil currents are not judged: a growing rotor mode moves the rotor, while the currents' p-p
after RC has converged is a few per cent of the PID-only value and beats by ±10 % (0.027–0.034 A
over 2 s at 200 Hz), which over the judged 0.2 s reads as up to +0.49 /s of "growth".
The repetitive controller runs only where its loop is stable at the set speed
(``rc_guard.held_off``); the report's ``rc`` says whether it ran and why not.

run-up: from enable_at_s the speed ramps from runup_start_hz to runup_top_hz and back
(runup_rate_hz_s); the repetitive delay is retuned every sample and its output faded in
only inside its stable speed band (``rc_guard.widest``: the whole rotor's loop with RC), out
elsewhere. The report holds the 1× response vs speed (displacement and
current at each bearing, from the run by synchronous demodulation) beside the linear
prediction of the Campbell model (``analysis.rotor.response``).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from .. import metrics
from ..bearing import scenario as bearing_scenario
from ..simulator import Traces
from . import cg_guard, rc_guard
from .figures import CHANNELS, coordinates
from .simulator import Simulator

WINDOW_S = bearing_scenario.WINDOW_S
#: an envelope below this fraction of the largest coordinate's (a tilt counted as the displacement
#: l·φ it makes at the bearings) is round-off, not motion: a rotor whose tilt is never excited has
#: a tilt of ~1e-12 µrad, whose envelope is noise
ROUNDOFF_REL = 1e-9


def _bearing_view(tr: Traces, bearing: str = "a") -> Traces:
    """The bearing scenario's trace names for channel ``bearing``-x, so its metrics apply unchanged."""
    return {**tr, "ix_A": tr[f"i_{bearing}x_A"], "x_um": tr[f"x_{bearing}_um"]}


def trend(tr: Traces, v: Mapping[str, Any]) -> dict:
    """The bearing's trend (``bearing.scenario.growth_rates``, ``judge``) over every coordinate of
    the rotor's motion (``figures.coordinates``) after enable_at_s: the fastest growth rate,
    whether it counts as growth, which coordinate it is, and the rate of each. An envelope below
    :data:`ROUNDOFF_REL` of the largest coordinate's counts as that floor."""
    co = coordinates(tr, v)
    names = list(co)
    co["t_s"] = tr["t_s"]
    _, start = bearing_scenario.trend_span(tr, v["speed_hz"], v["enable_at_s"])
    judged = tr["t_s"] >= start
    floors = {}
    if np.count_nonzero(judged) > 1:
        half = 0.5 * (float(v["bearing_b_z_m"]) - float(v["bearing_a_z_m"]))
        scale = {k: half if k.startswith("tilt") else 1.0 for k in names}     # a tilt as l·φ at the bearings
        largest = max(float(np.ptp(co[k][judged])) * scale[k] for k in names)
        floors = {k: max(ROUNDOFF_REL * largest / scale[k], metrics.ROUNDOFF_PP) for k in names}
    rates = bearing_scenario.growth_rates(co, names, v["speed_hz"], v["enable_at_s"], floors)
    finite = {k: g for k, g in rates.items() if math.isfinite(g)}
    return {**bearing_scenario.judge(rates), "fastest": max(finite, key=finite.get) if finite else None,
            "per_coordinate": rates}


def rc_status(v: Mapping[str, Any], held_off: str | None, status: Mapping[str, Any]) -> dict:
    """The report's ``rc``: switched on (``enable_rc``), running at the end of the run, and why it
    was held off (None: it ran as switched)."""
    return {"switched_on": bool(v["enable_rc"]), "running": bool(status["rc_active"]), "held_off": held_off}


def cg_status(v: Mapping[str, Any], held_off: str | None, status: Mapping[str, Any]) -> dict:
    """The report's ``cg``: switched on (``enable_cg``), running at the end, why it was held off."""
    return {"switched_on": bool(v["enable_cg"]), "running": bool(status["cg_active"]), "held_off": held_off}


def run_steady(v: dict, guard_rc: bool = True, guard_cg: bool = True) -> tuple[Traces, dict]:
    """The bearing's scenario and report (``bearing.scenario.run_split``, ``window_report``, on
    bearing A's x channel) on the whole rotor. Its linear verdict is the single-axis loop's, so it
    is not used here: "stable" is the simulation's (no touchdown, no clipping at the end, no
    coordinate growing: :func:`trend`); the rotor's own linear stability is
    ``maglev analyze xu2017-rotor``. RC is held off where its loop is unstable at the set speed
    (``rc_guard.held_off``); ``guard_rc=False`` runs it as switched anyway (to show what it does).
    C_g is held off where its orbit would near the backup clearance (``cg_guard.held_off``, the
    cylindrical resonance), and RC with it; ``guard_cg=False`` runs it as switched."""
    held_cg = cg_guard.held_off(v) if guard_cg else None
    if held_cg and v["enable_rc"]:
        held = f"RC held off at {float(v['speed_hz']):g} Hz: it runs only with C_g, which is held off there"
    else:
        held = rc_guard.held_off(v) if guard_rc else None
    sim = Simulator(v, rc_held_off=held, cg_held_off=held_cg)
    tr, n, sat_end = bearing_scenario.run_split(sim, v["duration_s"])
    status = sim.status()
    tnd = trend(tr, v)
    stable = bearing_scenario.is_stable(None, status["touchdown"], sat_end, tnd["growing"])
    report = bearing_scenario.window_report(_bearing_view(tr), v, status, n, sim.dt_s, stable, trend=tnd,
                                            rc=rc_status(v, held, status))
    report["cg"] = cg_status(v, held_cg, status)
    t_end = float(tr["t_s"][-1]) + sim.dt_s
    last = metrics.window(tr["t_s"], t_end - WINDOW_S, t_end)
    report["metrics"]["channels_after"] = {c: {"pp_current_A": metrics.peak_to_peak(tr[f"i_{c}_A"][last]),
                                               "dc_current_A": metrics.dc(tr[f"i_{c}_A"][last])} for c in CHANNELS}
    return tr, report


def run_scenario(values: Mapping[str, Any], duration_s: float | None = None,
                 guard_rc: bool = True, guard_cg: bool = True) -> tuple[Traces, dict]:
    """The preset's scenario (``steady`` or ``run-up``); ``guard_rc``, ``guard_cg``: as :func:`run_steady`."""
    v = dict(values)
    if v["scenario"] == "run-up":
        from .runup import run_runup

        return run_runup(v, duration_s)
    if duration_s is not None:
        v["duration_s"] = duration_s
    return run_steady(v, guard_rc, guard_cg)
