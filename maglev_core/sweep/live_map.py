"""A small two-parameter map around the current values (the dashboard's live map, issue 13).

Each point is one scenario run exactly as ``maglev simulate`` and ``maglev sweep`` run it
(:func:`.engine.run_point`): its report carries the linear verdict of the loop as simulated
(``verdict.level``, issue 8's analysis) and the simulated metric. The map is the grid of both;
the *best point* is the one with the lowest metric among the points that are stable by the
linear analysis *and* in the simulation (no touchdown, no growth), offered only where it is lower
than at the current values by more than the metric's noise (:data:`NOISE`).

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
#: the smallest difference of each metric that counts (its noise): the precision the paper and the
#: report quote (power 6.72 W, currents 0.017 / 0.042 A) and ≥ 5× what the metric moves by when the
#: run is 10–30 ms longer at the paper's values (p-p current 0.2 mA, power and RMS current 5 µ).
#: "Best" needs a gain beyond it: 6.714 against 6.72 W is no better point
NOISE = {"metrics.after.power_W": 0.01, "metrics.after.pp_current_A": 1e-3, "metrics.after.rms_current_A": 1e-3}
#: the colour scale spans the stable points' metric from its minimum to this quantile (a few
#: near-unstable points with large values stretched it: 95 % of the cells were one colour)
SCALE_QUANTILE = 0.9
#: spans offered around the current value: a fraction of |value| on either side, or the full range
SPANS = {"±25 %": 0.25, "±50 %": 0.5, "±100 %": 1.0, "full range": math.inf}
DEFAULT_N = 25


def axis_values(space: ParamSpace, name: str, current: float, span: float, n: int = DEFAULT_N) -> np.ndarray:
    """``n`` values of ``name`` around ``current``: ``current·(1 ± span)`` clipped to the
    parameter's allowed range (a zero value spans ±10 % of the range; ``inf``: the whole range),
    each rounded to the parameter's resolution (:meth:`~maglev_core.params.Param.rounded`)."""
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
    # written as a person would type them (the parameter's resolution): "go to the best point"
    # puts 604 into the input, not 604.1666666666666
    return np.array([p.rounded(x) for x in xs])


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
    around: tuple[float, float] | None = None   # the (x, y) values the map was computed around

    @property
    def ok(self) -> np.ndarray:
        """Points stable by the linear analysis and in the simulation, with a metric."""
        return self.linear_stable & self.sim_stable & ~self.touchdown & np.isfinite(self.value)

    @property
    def noise(self) -> float:
        """The smallest difference of the metric that counts (:data:`NOISE`)."""
        return NOISE.get(self.metric, 0.0)

    def reference(self) -> tuple[int, int] | None:
        """(i, j) of the grid point nearest the values the map was computed around (None: outside)."""
        if self.around is None:
            return None
        x, y = self.around
        if not (min(self.xs) <= x <= max(self.xs) and min(self.ys) <= y <= max(self.ys)):
            return None
        return int(np.argmin(np.abs(self.xs - x))), int(np.argmin(np.abs(self.ys - y)))

    def colour_range(self) -> tuple[float, float] | None:
        """The colour scale's (low, high) over the :attr:`ok` points: the minimum to the
        :data:`SCALE_QUANTILE` quantile, at least :attr:`noise` wide; None without ok points."""
        v = self.value[self.ok]
        if not v.size:
            return None
        lo = float(v.min())
        return lo, max(float(np.quantile(v, SCALE_QUANTILE)), lo + (self.noise or 1e-12))

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.ys), len(self.xs)

    def best(self) -> tuple[int, int] | None:
        """(i, j) of a point stable both ways whose metric is lower than the reference point's
        (:meth:`reference`, when it is stable) by more than :attr:`noise`; of the points within
        the noise of the lowest, the one nearest the reference (not a cell at the map's edge that
        is as good). None if there is no such point."""
        ok = self.ok
        if not ok.any():
            return None
        v = np.where(ok, self.value, np.inf)
        low = float(v.min())
        ref = self.reference()
        if ref is not None and ok[ref[1], ref[0]] and v[ref[1], ref[0]] - low <= self.noise:
            return None
        jj, ii = np.nonzero(v <= low + self.noise)
        ci, cj = ref if ref is not None else ((len(self.xs) - 1) / 2, (len(self.ys) - 1) / 2)
        k = int(np.argmin((ii - ci) ** 2 + (jj - cj) ** 2))
        return int(ii[k]), int(jj[k])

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
                     stable, touch, base, time.perf_counter() - t0,
                     around=(float(values[x_name]), float(values[y_name])))
