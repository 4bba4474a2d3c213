"""Linear stability over a grid, from the analysis's own loops (``maglev analyze --map``).

A point's *margin* is negative when the sampled closed loop, exactly as the kernel runs it,
is stable:

* bearing — issue 8's exact count of closed-loop poles outside the unit circle
  (``analysis.bearing.verdict.SampledLoop.count_outside``: eigenvalues of the loop without
  RC plus the argument principle for the RC part, so its cost does not grow with the delay
  line); repetitive control without C_g (as it runs, ``effective_switches``) is unstable;
  margin = (number of unstable poles) − 0.5, so the boundary (margin 0) lies between a
  stable and an unstable grid point;
* table — max |z| − 1 over the roots of the three axis loops' characteristic polynomials
  (``analysis.table.loops``) at the base gains (the fuzzy tuner's base point). These are
  affine in the axis gains: along a row in which one gain changes they are built at two
  values, checked at a third (to 1e-9) and interpolated for the rest (a python-control build
  is ≈ 20 ms a point, the roots microseconds); where the check fails every point is built.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping, Sequence

import numpy as np

Arrays = list[np.ndarray]


def _bearing_arrays(v: Mapping[str, Any]) -> tuple[Arrays, bool]:
    return [], False  # the verdict builds (and caches) its own blocks


def _bearing_margin(arrays: Arrays, v: Mapping[str, Any]) -> float:
    from ..analysis.bearing.verdict import SampledLoop, effective_switches

    cg, rc = effective_switches(v)
    if rc and not cg:
        return math.inf
    return float(SampledLoop(v).count_outside(1.0)) - 0.5


def _table_arrays(v: Mapping[str, Any]) -> tuple[Arrays, bool]:
    from ..analysis.table import loops as T

    dt = 1.0 / v["sample_rate_hz"]
    out = []
    for j, axis in enumerate(T.AXES):
        d0, np_, ni, nd = T.char_parts(v, j, dt)
        kp, ki, kd = T.gains(v, axis)
        out.append(np.asarray(T.poly_add(d0, kp * np_, ki * ni, kd * nd), dtype=float))
    return out, False


def _table_margin(arrays: Arrays, v: Mapping[str, Any]) -> float:
    return float(max(np.max(np.abs(np.roots(p))) for p in arrays) - 1.0)


SYSTEMS: dict[str, tuple[Callable, Callable]] = {
    "bearing": (_bearing_arrays, _bearing_margin),
    "table": (_table_arrays, _table_margin),
}


def margin(system: str, v: Mapping[str, Any]) -> float:
    build, evaluate = SYSTEMS[system]
    arrays, _ = build(v)
    return evaluate(arrays, v)


def _varying(settings: Sequence[Mapping[str, Any]]) -> str | None:
    """The one numeric parameter that differs between the settings, if exactly one does."""
    names = set().union(*(s.keys() for s in settings))
    varying = [n for n in names if len({repr(s.get(n)) for s in settings}) > 1]
    if len(varying) != 1:
        return None
    n = varying[0]
    ok = all(isinstance(s.get(n), (int, float)) and not isinstance(s.get(n), bool) for s in settings)
    return n if ok else None


def margins(system: str, base: Mapping[str, Any], settings: Sequence[Mapping[str, Any]]) -> list[float]:
    """Margins of ``base`` updated by each setting (see the module docstring for the reuse)."""
    build, evaluate = SYSTEMS[system]
    points = [{**base, **s} for s in settings]
    name = _varying(settings) if len(settings) >= 4 and system == "table" else None
    if name is not None:
        xs = [float(p[name]) for p in points]
        lo, hi = min(xs), max(xs)
        a0, _ = build(points[xs.index(lo)])
        a1, _ = build(points[xs.index(hi)])
        mid = sorted(range(len(xs)), key=lambda k: abs(xs[k] - 0.5 * (lo + hi)))[0]
        am, _ = build(points[mid])
        t = (xs[mid] - lo) / (hi - lo) if hi > lo else 0.0
        shapes_ok = all(x.shape == y.shape == z.shape for x, y, z in zip(a0, a1, am))
        if shapes_ok and hi > lo:
            pred = [x + t * (y - x) for x, y in zip(a0, a1)]
            scale = max(float(np.max(np.abs(x))) for x in a0 + a1) or 1.0
            if all(np.allclose(p, m, rtol=1e-9, atol=1e-12 * scale) for p, m in zip(pred, am)):
                out = []
                for p, x in zip(points, xs):
                    tt = (x - lo) / (hi - lo)
                    out.append(evaluate([u + tt * (w - u) for u, w in zip(a0, a1)], p))
                return out
    return [evaluate(build(p)[0], p) for p in points]
