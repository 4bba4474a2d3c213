"""Run-up / coast-down of the whole rotor, and its 1× response beside the linear prediction.

The speed ramps runup_start_hz → runup_top_hz → runup_start_hz at runup_rate_hz_s from
enable_at_s. The kernel retunes the repetitive delay every sample and fades the repetitive
output in (over rc_fade_s) only inside its stable band, out outside it. The band is the whole
rotor's (``analysis.rotor.campbell.rc_speed_bands``: the argument-principle count of
``analysis.rotor.repetitive_loop`` on a 5 Hz speed grid, edges bisected to 0.25 Hz; ``rc_guard``,
which also holds RC off in the steady scenario outside it), computed once before the run: one
count costs tens of milliseconds, far more than a sample's retune (``rc_tuning``), so the kernel gets the band's edges, not a per-sample test.

1× response from the run: the displacement at each bearing plane and each coil current
demodulated with the rotor angle θ(t) over windows of ``WINDOW_REVS`` revolutions (amplitude
2·|mean(s·e^{−jθ})|), reported against the speed; the prediction is
``analysis.rotor.response.sweep`` at the same speeds (repetitive control on inside the band).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..simulator import Traces, concat_traces
from . import rc_guard
from .simulator import Simulator

WINDOW_S = 0.05
CHANNELS = ("ax", "ay", "bx", "by")
#: points of the response curve
N_POINTS = 40


def rc_band(v: dict) -> tuple[float, float]:
    """Stable speed band of the repetitive controller on the whole rotor (``rc_guard.widest``: the
    widest band of ``analysis.rotor.campbell.rc_speed_bands``, every block as set, RC on, all four
    channels)."""
    return rc_guard.widest(v)


def _demodulate(t: np.ndarray, speed: np.ndarray, sig: np.ndarray, dt: float, edges: np.ndarray) -> np.ndarray:
    theta = np.cumsum(2.0 * math.pi * speed * dt)
    out = np.full(len(edges) - 1, np.nan)
    for k in range(len(edges) - 1):
        sl = slice(int(edges[k]), int(edges[k + 1]))
        s = sig[sl] - np.mean(sig[sl])
        out[k] = 2.0 * abs(np.mean(s * np.exp(-1j * theta[sl])))
    return out


def run_runup(v: dict, duration_s: float | None = None) -> tuple[Traces, dict]:
    band = rc_band(v)
    t_ramp = 2.0 * (v["runup_top_hz"] - v["runup_start_hz"]) / v["runup_rate_hz_s"]
    total = v["enable_at_s"] + t_ramp if duration_s is None else duration_s
    sim = Simulator(v, ramp=True, band_hz=band)
    n = int(round(total / sim.dt_s))
    chunks = []
    step = int(round(0.1 / sim.dt_s))
    for k in range(0, n, step):
        chunks.append(sim.advance(min(step, n - k)))
    tr = concat_traces(chunks)
    status = sim.status()
    dt = sim.dt_s
    # response windows on the ramp, each about a constant speed step
    t = tr["t_s"]
    on = np.flatnonzero(t >= v["enable_at_s"])
    edges = np.linspace(on[0] if on.size else 0, len(t), 2 * N_POINTS + 1).astype(int)
    speeds = np.array([np.mean(tr["speed_hz"][edges[k]:edges[k + 1]]) for k in range(len(edges) - 1)])
    measured: dict[str, Any] = {"speed_hz": speeds.tolist(),
                                "phase": ["up" if k < N_POINTS else "down" for k in range(len(speeds))]}
    for c in CHANNELS:
        measured[f"{c}_um"] = _demodulate(t, tr["speed_hz"], tr[f"{c[1]}_{c[0]}_um"], dt, edges).tolist()
        measured[f"i_{c}_A"] = _demodulate(t, tr["speed_hz"], tr[f"i_{c}_A"], dt, edges).tolist()
    from ..analysis.rotor import response

    up = speeds[:N_POINTS]
    predicted = response.sweep(v, up, rc_band=band if math.isfinite(band[0]) else None)
    pred = {"speed_hz": up.tolist(), **{k: [p[k] for p in predicted] for k in predicted[0] if k != "speed_hz"}}
    peaks = {}
    for c in CHANNELS:
        arr = np.asarray(measured[f"{c}_um"][:N_POINTS])
        j = int(np.nanargmax(arr))
        pj = int(np.argmax(pred[f"{c}_um"]))
        peaks[c] = {"peak_um": float(arr[j]), "at_hz": float(up[j]),
                    "predicted_peak_um": float(pred[f"{c}_um"][pj]), "predicted_at_hz": float(up[pj])}
    report = {
        "stable": not status["touchdown"],
        "touchdown": status["touchdown"],
        "saturated": status["saturated"],
        "duration_s": n * dt,
        "metrics": {
            "rc_band_hz": list(band),
            "peaks": peaks,
        },
        "response": {"measured": measured, "predicted": pred},
    }
    return tr, report
