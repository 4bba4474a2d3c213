"""Fast stability verdict for the dashboard: ``stability_badge(values)`` in well under 100 ms.

It examines the sampled loop exactly as the simulator runs it (enabled parts, sample rate,
computation delay, speed) by its eigenvalues, then the sensitivity peak on a coarse grid:

* ``unstable`` — a pole outside the unit circle (the detail names it: frequency and growth
  rate), or repetitive control on without C_g (its DC integration ramps against gravity);
* ``marginal`` — stable, but the slowest mode decays slower than :data:`SLOW_DECAY_PER_S`,
  or the sensitivity peak is in ISO 14839-3 zone D (≥ 14 dB);
* ``stable`` — otherwise.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ...bearing import chain
from ..common import db, iso_zone, to_s_plane
from . import frequency, loops

#: a mode decaying slower than this (1/s, i.e. τ > 0.5 s) makes the badge "marginal"
SLOW_DECAY_PER_S = 2.0


def stability_badge(v: Mapping[str, Any]) -> dict:
    """``{"level": "stable|marginal|unstable", "detail": str, "worst_pole_hz", "growth_per_s",
    "sensitivity_peak_db", "iso_zone"}`` for the current values."""
    enabled = chain.enabled(v)
    cg, rc = "cg" in enabled, "rc" in enabled
    loop = loops.sampled_loop(v, enabled)
    poles = loop.poles()
    dc = None
    if rc:
        poles, dc = loops.split_dc_mode(poles, True)
    j = int(np.argmax(np.abs(poles)))
    s = complex(to_s_plane(poles[j:j + 1], loop.dt)[0])
    f_hz, growth = abs(s.imag) / (2 * math.pi), s.real
    out = {"level": "stable", "detail": "", "worst_pole_hz": f_hz, "growth_per_s": growth,
           "sensitivity_peak_db": math.nan, "iso_zone": None}
    if abs(poles[j]) > 1.0:
        out["level"] = "unstable"
        out["detail"] = f"pole at {f_hz:.1f} Hz grows at {growth:.3g} 1/s (|z| = {abs(poles[j]):.6f})"
        return out
    if rc and not cg:
        out["level"] = "unstable"
        out["detail"] = "repetitive control without C_g integrates the gravity current: DC ramps"
        return out
    w_nyq = math.pi * v["sample_rate_hz"]
    w = np.concatenate([np.geomspace(2 * math.pi * 1.0, w_nyq, 500), np.linspace(0.1 * w_nyq, w_nyq, 300)])
    comp = frequency.sampled(v, w)
    peak = float(np.max(np.abs(1.0 / (1.0 + comp.loop(enabled, float(v["krc"]))))))
    peak_db = db(peak)
    out["sensitivity_peak_db"], out["iso_zone"] = peak_db, iso_zone(peak_db)
    msgs = []
    if -growth < SLOW_DECAY_PER_S:
        msgs.append(f"slowest mode {f_hz:.1f} Hz decays at only {-growth:.3g} 1/s")
    if out["iso_zone"] == "D":
        msgs.append(f"sensitivity peak {peak_db:.1f} dB (ISO zone D)")
    if msgs:
        out["level"] = "marginal"
        out["detail"] = "; ".join(msgs)
    else:
        out["detail"] = (f"slowest mode {f_hz:.1f} Hz decays at {-growth:.3g} 1/s; "
                         f"sensitivity peak {peak_db:.1f} dB (ISO zone {out['iso_zone']})")
    return out
