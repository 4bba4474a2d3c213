"""Metrics computed from traces: windows, DC / peak-to-peak / RMS, settling and step figures.

Plain NumPy on recorded arrays; used by the scenario reports, the CLI and the dashboard's
live figures alike, so that every place shows the same numbers.
"""

from __future__ import annotations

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
    return float(tw[last] + period_s - t_start)
