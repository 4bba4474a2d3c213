"""Metrics computed from traces: windows, DC / peak-to-peak / RMS, settling and step figures.

Plain NumPy on recorded arrays; used by the scenario reports, the CLI and the dashboard's
live figures alike, so that every place shows the same numbers.
"""

from __future__ import annotations

import math

import numpy as np


def window(t: np.ndarray, t0: float, t1: float) -> slice:
    """Index slice of samples with t0 <= t < t1 (t sorted ascending)."""
    i0 = int(np.searchsorted(t, t0, side="left"))
    i1 = int(np.searchsorted(t, t1, side="left"))
    return slice(i0, i1)


def dc(x: np.ndarray) -> float:
    """Mean value (the DC component) of a window."""
    return float(np.mean(x)) if x.size else float("nan")


def peak_to_peak(x: np.ndarray) -> float:
    return float(np.max(x) - np.min(x)) if x.size else float("nan")


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if x.size else float("nan")


def envelope(t: np.ndarray, x: np.ndarray, period_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Peak |x| over consecutive windows of ``period_s``: (window start times, peaks)."""
    if x.size == 0:
        return np.zeros(0), np.zeros(0)
    dt = float(t[1] - t[0]) if t.size > 1 else period_s
    n = max(1, int(round(period_s / dt)))
    m = x.size // n
    if m == 0:
        return t[:1].copy(), np.array([np.max(np.abs(x))])
    peaks = np.max(np.abs(x[: m * n].reshape(m, n)), axis=1)
    return t[: m * n : n].copy(), peaks


def envelope_settling_time(t: np.ndarray, x: np.ndarray, t_start: float, period_s: float,
                           fraction: float = 0.05) -> float:
    """Time after ``t_start`` until the peak-|x| envelope stays within ``fraction`` of its total change.

    The envelope is the peak |x| per ``period_s`` window (one revolution for a rotor). It
    starts at its value in the window before ``t_start`` and ends at its value in the last
    window; the result is when it last leaves ``final ± fraction·|initial − final|``.
    Returns NaN when there is nothing to settle.
    """
    tw, peaks = envelope(t, x, period_s)
    before = peaks[tw + period_s <= t_start]
    after_mask = tw >= t_start
    if before.size == 0 or not after_mask.any():
        return float("nan")
    initial, final = before[-1], peaks[-1]
    band = fraction * abs(initial - final)
    outside = np.abs(peaks - final) > band
    idx = np.nonzero(outside & after_mask)[0]
    if idx.size == 0:
        return 0.0
    last = idx[-1]
    return round(float(tw[last] + period_s - t_start), 9)


#: a peak-to-peak value below this counts as this (round-off) in :func:`envelope_growth_per_s`
ROUNDOFF_PP = 1e-12


def envelope_growth_per_s(t: np.ndarray, x: np.ndarray, window_s: float, t_from: float | None = None,
                          floor: float = ROUNDOFF_PP) -> float:
    """Growth rate (1/s) of the peak-to-peak envelope of ``x``: the least-squares slope of
    ln(max(p-p, ``floor``)) over consecutive windows of ``window_s`` from ``t_from`` (default:
    the second half). Positive: the oscillation grows (e^(rate·t)); negative: it decays. NaN if
    fewer than three windows fit. A p-p below ``floor`` (round-off, in the unit of ``x``) counts
    as ``floor``: an envelope that stays there has rate 0, one that grows out of it a positive one."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.size < 2:
        return float("nan")
    t0 = 0.5 * (t[0] + t[-1]) if t_from is None else t_from
    edges = np.arange(t0, t[-1] + 1e-12, window_s)
    if edges.size < 4:
        return float("nan")
    idx = np.searchsorted(t, edges)
    a, b = idx[:-1], idx[1:]
    keep = b - a >= 2
    a, b = a[keep], b[keep]
    if a.size < 3:
        return float("nan")
    # max − min of each window x[a:b] at once (the windows are consecutive: b[k] ≤ a[k+1])
    ends = np.append(a, b[-1])
    pp = (np.maximum.reduceat(x[:b[-1]], ends[:-1]) - np.minimum.reduceat(x[:b[-1]], ends[:-1]))
    gaps = b[:-1] < a[1:]                       # a window shorter than the next start: recompute it
    for k in np.flatnonzero(gaps):
        pp[k] = np.ptp(x[a[k]:b[k]])
    tc = [0.5 * (t[i] + t[j - 1]) for i, j in zip(a, b)]
    lp = [math.log(max(float(v), floor)) for v in pp]
    return float(np.polyfit(tc, lp, 1)[0])


# --- step and disturbance responses (used by the table's scenario report) ------------------

def first_crossing(t: np.ndarray, x: np.ndarray, level: float) -> float:
    """First time the rising signal ``x`` reaches ``level`` (linear interpolation); nan if never."""
    idx = np.flatnonzero(x >= level)
    if idx.size == 0:
        return float("nan")
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    x0, x1 = x[i - 1], x[i]
    return float(t[i - 1] + (level - x0) / (x1 - x0) * (t[i] - t[i - 1]))


def settling_time(t: np.ndarray, err: np.ndarray, band: float, t0: float) -> float:
    """Time after ``t0`` from which |err| stays within ``band`` to the end of the window; nan if never."""
    outside = np.flatnonzero(np.abs(err) > band)
    if outside.size == 0:
        return 0.0
    last = int(outside[-1])
    if last == err.size - 1:
        return float("nan")
    return float(t[last + 1] - t0)


def step_response(t: np.ndarray, y: np.ndarray, t0: float, y0: float, y1: float,
                  settle_frac: float = 0.02, final_frac: float = 0.1) -> dict[str, float]:
    """Step metrics of ``y`` going from ``y0`` to the target ``y1`` at ``t0`` (window = all of t ≥ t0).

    overshoot_pct: peak beyond the target, % of the step; rise_time_s: 10 % → 90 % of the step;
    settling_time_s: from t0 until within ``settle_frac`` of the step for good;
    steady_state_error_pct: target minus the mean over the last ``final_frac`` of the window, % of step.
    """
    sel = t >= t0
    tt, yy = t[sel], y[sel]
    span = y1 - y0
    if tt.size < 2 or span == 0:
        nan = float("nan")
        return {"overshoot_pct": nan, "rise_time_s": nan, "settling_time_s": nan, "steady_state_error_pct": nan}
    x = (yy - y0) / span                       # normalised: 0 -> 1
    n_final = max(1, int(final_frac * x.size))
    return {
        "overshoot_pct": float(max(0.0, np.max(x) - 1.0) * 100.0),
        "rise_time_s": first_crossing(tt, x, 0.9) - first_crossing(tt, x, 0.1),
        "settling_time_s": settling_time(tt, x - 1.0, settle_frac, t0),
        "steady_state_error_pct": float((1.0 - np.mean(x[-n_final:])) * 100.0),
    }


def recovery(t: np.ndarray, y: np.ndarray, t0: float, y_ref: float, band: float,
             final_s: float = 0.05) -> dict[str, float]:
    """Disturbance metrics after ``t0``: peak |y − y_ref|, time to stay within ``band``, final error.

    final_error is the mean of y − y_ref over the last ``final_s`` of the window.
    """
    sel = t >= t0
    tt, err = t[sel], y[sel] - y_ref
    if tt.size == 0:
        nan = float("nan")
        return {"peak": nan, "recovery_time_s": nan, "final_error": nan}
    return {
        "peak": float(np.max(np.abs(err))),
        "recovery_time_s": settling_time(tt, err, band, t0),
        "final_error": float(np.mean(err[tt >= tt[-1] - final_s])),
    }
