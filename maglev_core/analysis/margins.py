"""Gain and phase margins and the sensitivity peak, with the ISO 14839-3 zone.

The loop is broken at the amplifier input u (:mod:`.frequency`); L is its loop gain and
S = 1/(1 + L) the sensitivity there, as ISO 14839-3 measures it for magnetic bearings.
Zones by the peak of |S|: A < 9.5 dB, B < 12 dB, C < 14 dB, D above.

The rotor's negative stiffness makes the open loop unstable, so the loop is only
conditionally stable: there is an upper gain margin (the loop gain may grow by this much)
and a lower one (it may shrink by this much). ``control.stability_margins`` on a
frequency-response model (``control.frd``) finds all crossings; the upper margin is the
smallest above 1, the lower the largest below 1.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import control
import numpy as np

from . import frequency

#: ISO 14839-3 zone limits on the sensitivity peak, dB
ZONES = (("A", 9.5), ("B", 12.0), ("C", 14.0))


def iso_zone(peak_db: float) -> str:
    """ISO 14839-3 zone A–D of a sensitivity peak in dB."""
    for name, limit in ZONES:
        if peak_db < limit:
            return name
    return "D"


def _db(x: float) -> float:
    return 20.0 * math.log10(x) if x > 0 and math.isfinite(x) else (math.inf if x == math.inf else -math.inf)


def from_loop_response(w: np.ndarray, loop: np.ndarray, dt: float = 0.0) -> dict:
    """Margins of a loop gain given as its frequency response ``loop`` on grid ``w`` (rad/s)."""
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
    peak_db = _db(float(sens[j]))
    return {
        "gain_db": _db(g_up),
        "gain_f_hz": float(w_up / (2 * math.pi)),
        "gain_lower_db": _db(g_lo),
        "gain_lower_f_hz": float(w_lo / (2 * math.pi)),
        "phase_deg": float(p_min),
        "phase_f_hz": float(w_p / (2 * math.pi)),
        "sensitivity_peak_db": peak_db,
        "sensitivity_peak_f_hz": float(w[j] / (2 * math.pi)),
        "iso_zone": iso_zone(peak_db),
    }


def margins(v: Mapping[str, Any], sampled: bool = True, cg: bool | None = None, rc: bool | None = None,
            delay: int | None = None) -> dict:
    """Margins of the loop as configured (``enable_cg``/``enable_rc``, compute delay), for the
    sampled loop (default) or the continuous model (filtered derivative)."""
    cg = bool(v["enable_cg"]) if cg is None else cg
    rc = bool(v["enable_rc"]) if rc is None else rc
    w = frequency.dense_grid(v, sampled, w_min=2 * math.pi * 0.5)
    comp = frequency.sampled(v, w, delay=delay) if sampled else frequency.continuous(v, w)
    out = from_loop_response(w, comp.loop(cg, rc, float(v["krc"])), comp.dt)
    out["loop"] = ("PID" + (" + C_g" if cg else "") + (" + RC" if rc else "")
                   + (" sampled" if sampled else " continuous")
                   + (f", {int(v['compute_delay_samples']) if delay is None else delay}-sample delay" if sampled else ""))
    return out
