"""Linear stability margins over a grid, from the analysis's own loops (``maglev analyze --map``).

A point's margin is the largest |z| − 1 over the closed-loop poles of the sampled loop as the
kernel runs it (< 0: stable):

* bearing — eigenvalues of ``analysis.bearing.loops.sampled_loop`` (the enabled low-power parts), the
  structural DC mode of the repetitive loop removed as the analysis does; repetitive control
  on without C_g is unstable (its DC integration ramps), margin +inf;
* table — roots of the three axis loops' characteristic polynomials
  (``analysis.table.sampled_poles``) at the base gains (the fuzzy tuner's base point).

Speed: building a loop with python-control costs ~60 ms, its eigenvalues ~2 ms. Along a run
of points that differ in one parameter only, the loop's matrices are usually affine in that
parameter (a gain), so they are built at two values, checked at a third, and interpolated
exactly for the rest; where the check fails (e.g. the speed changes the delay length) every
point is built. Hand-written because no library does this reuse.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping, Sequence

import numpy as np

Arrays = list[np.ndarray]


def _bearing_arrays(v: Mapping[str, Any]) -> tuple[Arrays, bool]:
    from ..analysis.bearing import loops
    from ..bearing import chain

    enabled = chain.enabled(v)
    return [np.asarray(loops.sampled_loop(v, enabled).sys.A, dtype=float)], "rc" in enabled


def _bearing_margin(arrays: Arrays, v: Mapping[str, Any]) -> float:
    from ..analysis.bearing import loops
    from ..bearing import chain

    enabled = chain.enabled(v)
    if "rc" in enabled and "cg" not in enabled:
        return math.inf
    poles = np.linalg.eigvals(arrays[0])
    if "rc" in enabled:
        poles, _ = loops.split_dc_mode(poles, True)
    return float(np.max(np.abs(poles)) - 1.0) if poles.size else -1.0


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
    name = _varying(settings) if len(settings) >= 4 else None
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
