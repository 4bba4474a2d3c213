"""The papers' claims (``/work/shared/papers/README.md``, "Claims to reproduce") and what this
project simulates for them: the report's claim table, claimed vs simulated.

Each claim names the figure of the paper it is read from, the value, and the tolerance within
which the simulated value counts as reproducing it (stated, not tuned: 10 % of the claimed
value unless the claim itself is approximate, "≈"). The simulated value is read from the
scenario report (``maglev simulate PRESET --json``: ``system.run_scenario``) or from the linear
analysis' ranges — the same numbers those commands print, never recomputed here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping

from ..analysis.bearing.report import KG_HIGH_FIG4


@dataclass(frozen=True)
class Claim:
    """One claim: ``read(scenario_report, ranges)`` gives the simulated value (None: not available)."""

    name: str
    source: str
    paper: float
    unit: str
    rel_tol: float
    read: Callable[[Mapping[str, Any], Mapping[str, Any]], float | None]
    absolute: bool = False      # compare |simulated| (a sign the paper does not give)
    fitted: str = ""            # what of the model was calibrated to this very figure ("": a prediction)
    needs: tuple = ()           # switches the claim is about (on in the paper's experiment)


def _get(d: Mapping[str, Any], *path: str) -> float | None:
    for key in path:
        if not isinstance(d, Mapping) or key not in d:
            return None
        d = d[key]
    return None if d is None else float(d)


def _kg_high(_rep, rng) -> float | None:
    r = (rng.get("kg") or {}).get("continuous")
    return None if not r else float(r[1])


#: the low-power parts the paper switches on at 0.1 s
SWITCHED_ON = ("enable_cg", "enable_rc")

BEARING = (
    Claim("PID only: DC coil current", "Xu 2017 Fig. 7 (simulation)", 0.25, "A", 0.10,
          lambda r, _: _get(r, "metrics", "before", "dc_current_A")),
    Claim("PID only: p-p coil current", "Xu 2017 Fig. 7 (simulation)", 0.36, "A", 0.10,
          lambda r, _: _get(r, "metrics", "before", "pp_current_A"),
          fitted="the unbalance ε and the runout are chosen to give it (docs/models.md)"),
    Claim("C_g + RC on: DC coil current", "Xu 2017 Fig. 7 ('DC removed')", 0.0, "A", 0.0,
          lambda r, _: _get(r, "metrics", "after", "dc_current_A"), absolute=True, needs=SWITCHED_ON),
    Claim("C_g + RC on: p-p coil current", "Xu 2017 Fig. 7 (simulation)", 0.017, "A", 0.10,
          lambda r, _: _get(r, "metrics", "after", "pp_current_A"), needs=SWITCHED_ON),
    Claim("p-p reduction", "Xu 2017, experiment (0.36 → 0.042 A)", 88.3, "%", 0.10,
          lambda r, _: _get(r, "metrics", "pp_reduction_pct"), needs=SWITCHED_ON),
    Claim("supply current, PID only", "Xu 2017, experiment (28 V supply)", 0.49, "A", 0.10,
          lambda r, _: _get(r, "metrics", "before", "supply_current_A"),
          fitted="the power model's R and constant term are calibrated to 0.49 → 0.24 A (bearing/power.py)"),
    Claim("supply current, C_g + RC on", "Xu 2017, experiment (28 V supply)", 0.24, "A", 0.10,
          lambda r, _: _get(r, "metrics", "after", "supply_current_A"),
          fitted="the power model's R and constant term are calibrated to 0.49 → 0.24 A (bearing/power.py)", needs=SWITCHED_ON),
    Claim("power saved", "Xu 2017, abstract and experiment", 7.0, "W", 0.10,
          lambda r, _: _get(r, "metrics", "power_saved_W"),
          fitted="follows from the calibrated supply currents", needs=SWITCHED_ON),
    Claim("convergence after switch-on", "Xu 2017 Fig. 7 (simulation: ≈ 0.04 s)", 0.04, "s", 0.10,
          lambda r, _: _get(r, "metrics", "settling_time_s"), needs=SWITCHED_ON),
    Claim("k_g stable upper limit (continuous)", "Xu 2017 Fig. 4 (0 < k_g < 934)", KG_HIGH_FIG4, "V/(A·s)", 0.10,
          _kg_high),
)

TABLE = (
    Claim("fuzzy PID step: overshoot", "Hu 2009, step response (≈ 6 %)", 6.0, "%", 0.25,
          lambda r, _: _get(r, "metrics", "step", "overshoot_pct"),
          fitted="the base gains and the fuzzy output scale are chosen (docs/table.md)"),
    Claim("fuzzy PID step: rise time", "Hu 2009, step response (≈ 0.1 s)", 0.1, "s", 0.25,
          lambda r, _: _get(r, "metrics", "step", "rise_time_s"),
          fitted="the base gains and the fuzzy output scale are chosen (docs/table.md)"),
    Claim("fuzzy PID step: steady-state error", "Hu 2009, step response (≈ 2 %)", 2.0, "%", 0.25,
          lambda r, _: _get(r, "metrics", "step", "steady_state_error_pct"), absolute=True),
)

#: the rotor's scenario report is the bearing's on its A-x channel (bearing.scenario.window_report)
CLAIMS = {"bearing": BEARING, "rotor": BEARING[:-1], "table": TABLE}


def table(system: str, scenario_report: Mapping[str, Any], ranges: Mapping[str, Any],
          values: Mapping[str, Any] | None = None) -> list[dict]:
    """Rows ``{claim, source, paper, simulated, unit, deviation_pct, tolerance_pct, reproduces, fitted}``
    (``fitted``: what was calibrated to the figure, so agreeing with it is no prediction;
    ``not_compared``: why a claim about a switched-off part is not compared at ``values``).
    ``reproduces`` is None when the simulated value is missing (the run touched down, say);
    a claimed 0 has no relative deviation: it reproduces when |simulated| < 1e-3 of its unit."""
    rows = []
    for c in CLAIMS.get(system, ()):
        off = [n for n in c.needs if values is not None and not values.get(n, True)]
        if off:        # the claim is about parts these values leave off: not comparable
            rows.append({"claim": c.name, "source": c.source, "paper": c.paper, "simulated": None, "unit": c.unit,
                         "deviation_pct": None, "tolerance_pct": None, "reproduces": None,
                         "fitted": c.fitted or None, "not_compared": f"{', '.join(off)} off in these values"})
            continue
        sim = c.read(scenario_report, ranges)
        if sim is not None and not math.isfinite(sim):
            sim = None
        if sim is not None and c.absolute:
            sim = abs(sim)
        if sim is None:
            dev, ok = None, None
        elif c.paper == 0.0:
            dev, ok = None, bool(abs(sim) < 1e-3)
        else:
            dev = 100.0 * (sim / c.paper - 1.0)
            ok = bool(abs(dev) <= 100.0 * c.rel_tol)
        rows.append({"claim": c.name, "source": c.source, "paper": c.paper, "simulated": sim, "unit": c.unit,
                     "deviation_pct": dev, "tolerance_pct": 100.0 * c.rel_tol if c.paper else None,
                     "reproduces": ok, "fitted": c.fitted or None, "not_compared": None})
    return rows
