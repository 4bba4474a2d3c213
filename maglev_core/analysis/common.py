"""Helpers both machines' analyses use, written once: decibels, margins of a loop response
(with the ISO 14839-3 zone), a stable gain interval by grid + brentq, stable bands along a
parameter's slider track (:func:`track_bands`), and mode tables.

Margins: L is the loop gain where the loop is broken (the controller output), S = 1/(1 + L)
the sensitivity there, as ISO 14839-3 measures it for magnetic bearings. Zones by the peak
of |S|: A < 9.5 dB, B < 12 dB, C < 14 dB, D above. Both machines' rotors/tables have a
negative stiffness, so the open loop is unstable and the loop only conditionally stable:
there is an upper gain margin (the loop gain may grow by this much) and a lower one (it may
shrink by this much). ``control.stability_margins`` on a frequency-response model
(``control.frd``) finds all crossings; the upper margin is the smallest above 1, the lower
the largest below 1.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np
from scipy.optimize import brentq

from ..iso14839 import ZONES, iso_zone  # noqa: F401 - the zone limits live in one place


#: where the long reports say what they are doing (the CLI sets it to a stderr printer)
PROGRESS: Callable[[str], None] | None = None


def progress(stage: str) -> None:
    """Report a stage of a long analysis (``maglev analyze`` prints it on stderr)."""
    if PROGRESS is not None:
        PROGRESS(stage)


def db(x: float) -> float:
    """20·log10(x); +inf for x = inf, −inf for x ≤ 0 or NaN."""
    return 20.0 * math.log10(x) if x > 0 and math.isfinite(x) else (math.inf if x == math.inf else -math.inf)


def from_loop_response(w: np.ndarray, loop: np.ndarray, dt: float = 0.0) -> dict:
    """Margins of a loop gain given as its frequency response ``loop`` on grid ``w`` (rad/s)."""
    import control   # here, not at import: the verdict (every scenario) uses this module without it

    frd = control.frd(loop, w, dt=dt) if dt else control.frd(loop, w)
    gm, pm, sm, wpc, wgc, wms = control.stability_margins(frd, returnall=True)
    gm, pm, wpc, wgc = (np.atleast_1d(np.asarray(a, dtype=float)) for a in (gm, pm, wpc, wgc))
    up = [(g, f) for g, f in zip(gm, wpc) if g > 1 and np.isfinite(g)]
    lo = [(g, f) for g, f in zip(gm, wpc) if 0 < g < 1]
    g_up, w_up = min(up) if up else (math.inf, math.nan)
    g_lo, w_lo = max(lo) if lo else (0.0, math.nan)
    pms = [(abs(p), p, f) for p, f in zip(pm, wgc) if np.isfinite(p)]
    _, p_min, w_p = min(pms) if pms else (math.inf, math.inf, math.nan)
    sens = np.abs(1.0 / (1.0 + loop))
    j = int(np.argmax(sens))
    peak_db = db(float(sens[j]))
    return {
        "gain_db": db(g_up),
        "gain_f_hz": float(w_up / (2 * math.pi)),
        "gain_lower_db": db(g_lo),
        "gain_lower_f_hz": float(w_lo / (2 * math.pi)),
        "phase_deg": float(p_min),
        "phase_f_hz": float(w_p / (2 * math.pi)),
        "sensitivity_peak_db": peak_db,
        "sensitivity_peak_f_hz": float(w[j] / (2 * math.pi)),
        "iso_zone": iso_zone(peak_db),
    }


def stable_interval(margin: Callable[[float], float], current: float, grid: np.ndarray,
                    xtol: float = 1e-6) -> list[float] | None:
    """Connected interval of gains with ``margin(g) < 0`` containing ``current``.

    ``margin`` is negative when stable. The grid brackets the boundaries; brentq refines
    them to ``xtol`` (relative to the bracket's end, at least 1); an edge within that of 0 is
    reported as 0 (it is 0 to the precision it was found with: round-off must not make a
    boundary that sits at g = 0 read −1e-8 on one machine and +4e-7 on another). If ``current`` is unstable, the stable interval nearest to it is returned; if no
    grid point is stable, None. A boundary beyond the grid is reported as the grid's end.
    """
    grid = np.unique(np.append(np.asarray(grid, dtype=float), current))
    vals = np.array([margin(g) for g in grid])
    stable = vals < 0
    if not stable.any():
        return None
    j = int(np.searchsorted(grid, current))
    if not stable[j]:
        idx = np.flatnonzero(stable)
        j = int(idx[np.argmin(np.abs(grid[idx] - current))])
    lo = j
    while lo > 0 and stable[lo - 1]:
        lo -= 1
    hi = j
    while hi < grid.size - 1 and stable[hi + 1]:
        hi += 1
    def edge(a: int, b: int) -> float:
        tol = xtol * max(1.0, abs(grid[b]))
        x = float(brentq(margin, grid[a], grid[b], xtol=tol))
        return 0.0 if abs(x) <= tol else x     # a boundary at 0 (k_g = 0: C_g's pole at z = 1), to its tolerance
    low = edge(lo - 1, lo) if lo > 0 else float(grid[0])
    high = edge(hi, hi + 1) if hi < grid.size - 1 else float(grid[-1])
    return [low, high]


def to_s_plane(poles: np.ndarray, dt: float) -> np.ndarray:
    """Equivalent continuous poles s = ln(z)/h of sampled poles (identity for dt = 0)."""
    poles = np.asarray(poles, dtype=complex)
    if not dt:
        return poles
    with np.errstate(divide="ignore"):
        return np.log(poles) / dt


def mode_table(poles: np.ndarray, dt: float = 0.0, limit: int | None = None) -> list[dict]:
    """Modes (one per conjugate pair) sorted slowest-decaying first: pole, ζ, ω_n.

    For sampled loops ``z`` is the pole itself and s = ln(z)/h gives ζ and ω_n.
    """
    poles = np.asarray(poles, dtype=complex)
    s = to_s_plane(poles, dt)
    rows = []
    for p, sp in zip(poles, s):
        if p.imag < -1e-12 * max(1.0, abs(p)):
            continue
        wn = abs(sp)
        zeta = -sp.real / wn if wn > 0 and math.isfinite(wn) else (1.0 if sp.real <= 0 else -1.0)
        row = {"s_real": float(sp.real), "s_imag": float(sp.imag),
               "wn_rad_s": float(wn), "f_hz": float(abs(sp.imag) / (2 * math.pi)), "zeta": float(zeta)}
        if dt:
            row["z_abs"] = float(abs(p))
        rows.append(row)
    rows.sort(key=lambda r: -r["s_real"])
    return rows[:limit] if limit else rows


def newton_step(f: Callable[[np.ndarray], np.ndarray], z: np.ndarray) -> np.ndarray:
    """Newton steps dz (z − dz is the next iterate) for an analytic f at many points at once,
    the derivative by a forward difference of 1e-7·max(1, |z|) (one call of f on 2·len(z) points)."""
    h = 1e-7 * np.maximum(1.0, np.abs(z))
    f01 = f(np.concatenate([z, z + h]))
    f0, f1 = f01[:z.size], f01[z.size:]
    return f0 * h / (f1 - f0)


def split_dc_mode(poles: np.ndarray, sampled: bool, tol: float = 1e-7) -> tuple[np.ndarray, complex | None]:
    """Remove the structural DC eigenvalue (s = 0 / z = 1) of a loop with repetitive control.

    F_L(0) = 1, so the internal model integrates DC. With C_g the two integrators share the
    DC voltage in an undetermined ratio (a constant, not a growth); without C_g the PID
    wants x = 0 (current carries gravity) while the repetitive loop wants i = 0: it ramps.
    Returns (other poles, the removed pole or None).
    """
    poles = np.asarray(poles, dtype=complex)
    ref = 1.0 if sampled else 0.0
    if poles.size == 0:
        return poles, None
    j = int(np.argmin(np.abs(poles - ref)))
    if abs(poles[j] - ref) < tol:
        return np.delete(poles, j), complex(poles[j])
    return poles, None


def stable_bands(ok: Callable[[float], bool], xs: np.ndarray, tol: float) -> tuple[list[list[float]], list[bool]]:
    """Bands of ``xs`` (sorted) where ``ok`` holds, each edge bisected between a failing and a
    passing point to ``tol`` (the passing side is kept). Returns (bands, ok at each x)."""
    flags = [bool(ok(x)) for x in xs]
    bands, j = [], 0
    while j < len(xs):
        if not flags[j]:
            j += 1
            continue
        k = j
        while k + 1 < len(xs) and flags[k + 1]:
            k += 1
        lo = xs[j] if j == 0 else _bisect_edge(ok, xs[j - 1], xs[j], tol)
        hi = xs[k] if k == len(xs) - 1 else _bisect_edge(ok, xs[k + 1], xs[k], tol)
        bands.append([float(lo), float(hi)])
        j = k + 1
    return bands, flags


def track_bands(ok: Callable[[float], bool], p, coarse: int = 10, tol: float = 0.5) -> list[list[float]]:
    """Bands of ``p``'s range (a :class:`~maglev_core.params.Param`) where ``ok(value)`` holds,
    searched along its slider track (``p.track_value``: linear or log, so a gain spanning decades
    is searched as finely near 1e-4 as near 1e-2): ``coarse`` + 1 evenly spaced positions, each
    edge bisected to ``tol`` positions (the passing side kept). ``[[lo, hi], …]`` in values."""
    from ..params import TRACK_STEPS

    xs = np.linspace(0.0, float(TRACK_STEPS), coarse + 1)
    bands, _ = stable_bands(lambda x: ok(p.track_value(x)), xs, tol)
    return [[p.track_value(lo), p.track_value(hi)] for lo, hi in bands]


def _bisect_edge(ok: Callable[[float], bool], bad: float, good: float, tol: float) -> float:
    while abs(good - bad) > tol:
        mid = 0.5 * (good + bad)
        if ok(mid):
            good = mid
        else:
            bad = mid
    return good
