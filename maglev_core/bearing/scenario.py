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


def is_stable(tr: Traces, touchdown: bool, saturated_at_end: bool) -> bool:
    """No touchdown, no amplifier clipping in the last 50 ms, and a current that is not growing.

    Clipping at the end catches saturated limit cycles, whose peak-to-peak does not grow.
    """
    if touchdown or saturated_at_end:
        return False
    t_end = float(tr["t_s"][-1])
    last = metrics.window(tr["t_s"], t_end - WINDOW_S, t_end + 1.0)
    prev = metrics.window(tr["t_s"], t_end - 2 * WINDOW_S, t_end - WINDOW_S)
    pp_last = metrics.peak_to_peak(tr["ix_A"][last])
    pp_prev = metrics.peak_to_peak(tr["ix_A"][prev]) if prev.stop > prev.start else pp_last
    return bool(pp_last <= 1.2 * pp_prev + 1e-3)


def run_scenario(values: Mapping[str, Any], duration_s: float | None = None) -> tuple[Traces, dict]:
    v = dict(values)
    if duration_s is not None:
        v["duration_s"] = duration_s
    sim = Simulator(v)
    n = int(round(v["duration_s"] / sim.dt_s))
    n_last = min(n, int(round(WINDOW_S / sim.dt_s)))
    head = sim.advance(n - n_last)
    sat_head = sim.status()["saturated_samples"]
    tr = concat_traces([head, sim.advance(n_last)])
    status = sim.status()
    t_on = v["enable_at_s"]
    t_end = float(tr["t_s"][-1]) + sim.dt_s
    period = 1.0 / v["speed_hz"]
    report: dict[str, Any] = {
        "stable": is_stable(tr, status["touchdown"], status["saturated_samples"] > sat_head),
        "touchdown": status["touchdown"],
        "saturated": status["saturated"],
        "duration_s": n * sim.dt_s,
        "metrics": {},
    }
    m = report["metrics"]
    if t_on - WINDOW_S >= 0 and t_on < t_end:
        m["before"] = window_metrics(tr, t_on - WINDOW_S, t_on)
    m["after"] = window_metrics(tr, t_end - WINDOW_S, t_end)
    if "before" in m:
        before, after = m["before"], m["after"]
        m["pp_reduction_pct"] = 100.0 * (1.0 - after["pp_current_A"] / before["pp_current_A"]) \
            if before["pp_current_A"] > 0 else math.nan
        m["power_saved_W"] = before["power_W"] - after["power_W"]
        m["settling_time_s"] = metrics.envelope_settling_time(tr["t_s"], tr["ix_A"], t_on, period)
    else:
        m["settling_time_s"] = math.nan
    return tr, report
