"""A small two-parameter map around the current values (the dashboard's live map, issue 13).

Each point is one scenario run exactly as ``maglev simulate`` and ``maglev sweep`` run it
(:func:`.engine.run_point`): its report carries the linear verdict of the loop as simulated
(``verdict.level``, issue 8's analysis) and the simulated metric. The map is the grid of both;
the *best point* is the one with the lowest metric among the points that are stable by the
linear analysis *and* in the simulation (no touchdown, no growth).

No viser here: the dashboard (``app/map_panel.py``) runs :func:`compute` in a worker process
and draws the result.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from ..params import ParamError, ParamSpace
from .engine import run_point

#: machines the live map offers, with the metrics one can colour it by (all: lower is better)
#: and how they are named on the page
METRICS = {
    "bearing": {"metrics.after.power_W": "supply power at the end [W]",
                "metrics.after.pp_current_A": "coil current peak-to-peak at the end [A]",
                "metrics.after.rms_current_A": "coil current RMS at the end [A]"},
}
#: spans offered around the current value: a fraction of |value| on either side, or the full range
SPANS = {"±25 %": 0.25, "±50 %": 0.5, "±100 %": 1.0, "full range": math.inf}
DEFAULT_N = 25


def axis_values(space: ParamSpace, name: str, current: float, span: float, n: int = DEFAULT_N) -> np.ndarray:
    """``n`` values of ``name`` around ``current``: ``current·(1 ± span)`` clipped to the
    parameter's allowed range (a zero value spans ±10 % of the range; ``inf``: the whole range)."""
    p = space[name]
    if p.kind not in ("float", "int"):
        raise ParamError(f"{name} is not numeric: it cannot be a map axis")
    lo_allowed, hi_allowed = float(p.low), float(p.high)
    if math.isinf(span):
        lo, hi = lo_allowed, hi_allowed
    else:
        half = abs(float(current)) * span or 0.1 * (hi_allowed - lo_allowed)
        lo, hi = max(lo_allowed, current - half), min(hi_allowed, current + half)
    if not hi > lo:
        raise ParamError(f"{name}: no range around {current:g} inside [{lo_allowed:g}, {hi_allowed:g}]")
    xs = np.linspace(lo, hi, n)
    return np.round(xs) if p.kind == "int" else xs


@dataclass
class MapResult:
    """One computed map. Grids are indexed ``[j, i]``: ``j`` along y, ``i`` along x."""

    system: str
    x_name: str
    y_name: str
    xs: np.ndarray
    ys: np.ndarray
    metric: str
    value: np.ndarray          # the metric (NaN where the report has none)
    linear_stable: np.ndarray  # the verdict of the loop as simulated is not "unstable"
    sim_stable: np.ndarray     # the report's "stable" (verdict, no touchdown, no growth)
    touchdown: np.ndarray
    base: dict                 # the values the map was computed around (without x and y)
    elapsed_s: float
    extra: dict = field(default_factory=dict)

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.ys), len(self.xs)

    def best(self) -> tuple[int, int] | None:
        """(i, j) of the lowest metric among points stable both ways; None if there is none."""
        ok = self.linear_stable & self.sim_stable & ~self.touchdown & np.isfinite(self.value)
        if not ok.any():
            return None
        v = np.where(ok, self.value, np.inf)
        j, i = np.unravel_index(int(np.argmin(v)), v.shape)
        return int(i), int(j)

    def point(self, i: int, j: int) -> dict[str, float]:
        """The values of grid point (i, j) (column i along x, row j along y)."""
        if not (0 <= i < len(self.xs) and 0 <= j < len(self.ys)):
            raise ParamError(f"no map point ({i}, {j}): i in 0…{len(self.xs) - 1}, j in 0…{len(self.ys) - 1}")
        return {self.x_name: float(self.xs[i]), self.y_name: float(self.ys[j])}


def compute(system: str, values: Mapping[str, Any], x_name: str, xs: Sequence[float], y_name: str,
            ys: Sequence[float], metric: str) -> MapResult:
    """Run every grid point (row by row along y) and collect the verdict and the metric."""
    t0 = time.perf_counter()
    base = {k: v for k, v in values.items() if k not in (x_name, y_name)}
    ny, nx = len(ys), len(xs)
    value = np.full((ny, nx), np.nan)
    lin = np.zeros((ny, nx), bool)
    stable = np.zeros((ny, nx), bool)
    touch = np.zeros((ny, nx), bool)
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            r = run_point(system, {**base, x_name: float(x), y_name: float(y)})
            m = r.get(metric)
            value[j, i] = m if isinstance(m, (int, float)) and m is not None and math.isfinite(m) else np.nan
            lin[j, i] = r.get("verdict.level") != "unstable"
            stable[j, i] = bool(r.get("stable"))
            touch[j, i] = bool(r.get("touchdown"))
    return MapResult(system, x_name, y_name, np.asarray(xs, float), np.asarray(ys, float), metric, value, lin,
                     stable, touch, base, time.perf_counter() - t0)
