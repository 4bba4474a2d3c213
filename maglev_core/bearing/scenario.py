"""The headless ``xu2017`` scenario and its report (paper Fig. 7).

Start at the PID-only steady state, switch the enabled low-power parts on at
``enable_at_s``, run to ``duration_s``. Metrics are for the X-axis coil current of one
bearing: ``before`` is the 50 ms before enabling, ``after`` the last 50 ms.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from .. import metrics
from ..simulator import Traces, concat_traces
from .simulator import Simulator

WINDOW_S = 0.05


def window_metrics(tr: Traces, t0: float, t1: float) -> dict[str, float]:
    sl = metrics.window(tr["t_s"], t0, t1)
    ix = tr["ix_A"][sl]
    return {
        "dc_current_A": metrics.dc(ix),
        "pp_current_A": metrics.peak_to_peak(ix),
        "rms_current_A": metrics.rms(ix),
        "supply_current_A": metrics.dc(tr["supply_A"][sl]),
        "power_W": metrics.dc(tr["power_W"][sl]),
        "offset_um": metrics.dc(tr["x_um"][sl]),
    }


def orbit_metrics(tr: Traces, t0: float, t1: float) -> dict[str, float]:
    """The rotor's orbit in ``t0 <= t < t1``: its mean offset and peak-to-peak on both axes."""
    sl = metrics.window(tr["t_s"], t0, t1)
    x, y = tr["x_um"][sl], tr["y_um"][sl]
    return {"offset_x_um": metrics.dc(x), "offset_y_um": metrics.dc(y),
            "orbit_pp_x_um": metrics.peak_to_peak(x), "orbit_pp_y_um": metrics.peak_to_peak(y)}


def live_metrics(tr: Traces, seconds: float = WINDOW_S) -> dict[str, float]:
    """The report's window figures (:func:`window_metrics`) and the orbit (:func:`orbit_metrics`)
    over the last ``seconds`` of ``tr`` (the dashboard's live figures): the last
    ``round(seconds / dt)`` samples."""
    t = tr["t_s"]
    if t.size == 0:
        return {**window_metrics(tr, 0.0, 0.0), **orbit_metrics(tr, 0.0, 0.0)}
    dt = float(t[1] - t[0]) if t.size > 1 else seconds
    t1 = float(t[-1]) + 0.5 * dt
    return {**window_metrics(tr, t1 - seconds, t1), **orbit_metrics(tr, t1 - seconds, t1)}


#: an envelope growing faster than this (1/s) over the second half counts as growth
GROWTH_TOL_PER_S = 0.5


def trend_span(tr: Traces, speed_hz: float, t_from: float) -> tuple[float, float]:
    """(window, start) the trend is judged over: windows of one revolution (at least 20 ms) over
    the second half of the run, not before ``t_from``."""
    t = tr["t_s"]
    return max(1.0 / speed_hz, 0.02), max(t_from, 0.5 * (float(t[0]) + float(t[-1])))


def growth_rates(tr: Traces, names, speed_hz: float, t_from: float,
                 floors: Mapping[str, float] | None = None) -> dict[str, float]:
    """Growth rate (1/s) of the p-p envelope of each trace in ``names`` over :func:`trend_span`
    (``floors``: the round-off p-p per name, ``metrics.envelope_growth_per_s``'s default else)."""
    win, start = trend_span(tr, speed_hz, t_from)
    floors = floors or {}
    return {n: metrics.envelope_growth_per_s(tr["t_s"], tr[n], win, start, floors.get(n, metrics.ROUNDOFF_PP))
            for n in names}


def judge(rates: Mapping[str, float]) -> dict:
    """The fastest of the growth ``rates`` and whether it counts as growth (> :data:`GROWTH_TOL_PER_S`)."""
    finite = [g for g in rates.values() if math.isfinite(g)]
    g = max(finite) if finite else math.nan
    return {"envelope_growth_per_s": g, "growing": bool(math.isfinite(g) and g > GROWTH_TOL_PER_S)}


def trend(tr: Traces, speed_hz: float, t_from: float) -> dict:
    """The simulated trend after ``t_from``: growth rate of the displacement's and the coil
    current's p-p envelope over the second half of the run (windows of one revolution, at
    least 20 ms), and whether either grows."""
    return judge(growth_rates(tr, ("x_um", "ix_A"), speed_hz, t_from))


def is_stable(verdict_level: str | None, touchdown: bool, saturated_at_end: bool, growing: bool) -> bool:
    """The linear verdict of the loop as simulated is not "unstable", and the simulation agrees:
    no touchdown, no amplifier clipping in the last 50 ms (a saturated limit cycle does not
    grow), and an envelope that does not grow."""
    return bool(verdict_level != "unstable" and not touchdown and not saturated_at_end and not growing)


def loop_verdict(v: Mapping[str, Any]) -> dict:
    """``maglev_core.analysis.bearing.verdict`` of the loop as switched at the end of the run."""
    from ..analysis.bearing.verdict import verdict  # python-control is imported only when a report is made

    r = verdict(v, forecast=False, pole=False)   # the report's fields; the pole only where the reason names it
    return {"level": r["level"], "reason": r["reason"], "loop": r["loop"], "expect": r["expect"],
            "clearance": r["clearance"]["text"] if r["clearance"] else None}


def run_split(sim, duration_s: float) -> tuple[Traces, int, bool]:
    """Run ``sim`` for ``duration_s``, the last :data:`WINDOW_S` as a separate advance so that
    clipping at the end can be told from clipping earlier. Returns (traces, samples, whether the
    amplifier clipped in that last window). Shared with the whole rotor's scenario."""
    n = int(round(duration_s / sim.dt_s))
    n_last = min(n, int(round(WINDOW_S / sim.dt_s)))
    head = sim.advance(n - n_last)
    sat_head = sim.status()["saturated_samples"]
    tr = concat_traces([head, sim.advance(n_last)])
    return tr, n, sim.status()["saturated_samples"] > sat_head


def window_report(tr: Traces, v: Mapping[str, Any], status: Mapping[str, Any], n: int, dt: float, stable: bool,
                  **fields: Any) -> dict:
    """The scenario's report from traces with the bearing's names (``x_um``, ``ix_A`` …): stable,
    ``fields`` (verdict, trend), touchdown, and the window metrics before the switch-on and at the
    end, the p-p reduction, the power saved, the settling time. Shared with the whole rotor's
    scenario (which passes its bearing A-x channel under these names)."""
    t_on = v["enable_at_s"]
    t_end = float(tr["t_s"][-1]) + dt
    report: dict[str, Any] = {
        "stable": stable,
        **fields,
        "touchdown": status["touchdown"],
        "saturated": status["saturated"],
        "duration_s": n * dt,
        "metrics": {},
    }
    m = report["metrics"]
    if t_on - WINDOW_S >= 0 and t_on < t_end:
        m["before"] = window_metrics(tr, t_on - WINDOW_S, t_on)
    m["after"] = window_metrics(tr, t_end - WINDOW_S, t_end)
    if "before" in m:
        before, after = m["before"], m["after"]
        if status["touchdown"]:
            m["pp_reduction_pct"] = None
            m["pp_reduction_note"] = ("touched down: the rotor rests on the backup bearing, so the current "
                                      "after is not the controller's achievement")
        else:
            m["pp_reduction_pct"] = 100.0 * (1.0 - after["pp_current_A"] / before["pp_current_A"]) \
                if before["pp_current_A"] > 0 else math.nan
        m["power_saved_W"] = before["power_W"] - after["power_W"]
        m["settling_time_s"] = metrics.envelope_settling_time(tr["t_s"], tr["ix_A"], t_on, 1.0 / v["speed_hz"])
    else:
        m["settling_time_s"] = math.nan
    return report


def run_scenario(values: Mapping[str, Any], duration_s: float | None = None) -> tuple[Traces, dict]:
    v = dict(values)
    if duration_s is not None:
        v["duration_s"] = duration_s
    sim = Simulator(v)
    tr, n, sat_end = run_split(sim, v["duration_s"])
    status = sim.status()
    tnd = trend(tr, v["speed_hz"], v["enable_at_s"])
    ver = loop_verdict(v)
    stable = is_stable(ver["level"], status["touchdown"], sat_end, tnd["growing"])
    return tr, window_report(tr, v, status, n, sim.dt_s, stable, verdict=ver, trend=tnd)


def simulated_outcome(values: Mapping[str, Any], duration_s: float = 1.0) -> dict:
    """What the simulation does with the loop as switched, independent of any analysis: the
    low-power parts switched on at t = 0 from the PID-only steady state, ``duration_s`` run.
    ``{"outcome": "settles" | "grows" | "touches down", "touchdown_t_s", "envelope_growth_per_s"}``."""
    v = dict(values, enable_at_s=0.0, warmup_s=min(float(values["warmup_s"]), 0.2))
    sim = Simulator(v)
    tr = sim.advance(int(round(duration_s / sim.dt_s)))
    tnd = trend(tr, v["speed_hz"], 0.0)
    hit = np.flatnonzero(tr["contact"] > 0)
    if hit.size:
        out = "touches down"
    elif tnd["growing"]:
        out = "grows"
    else:
        out = "settles"
    return {"outcome": out, "touchdown_t_s": float(tr["t_s"][hit[0]]) if hit.size else None,
            "envelope_growth_per_s": tnd["envelope_growth_per_s"]}
