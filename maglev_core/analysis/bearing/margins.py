"""Gain and phase margins and the sensitivity peak of the bearing loop, with the ISO 14839-3 zone.

The loop is broken at the amplifier input u (:mod:`.frequency`); the margins of its loop
gain are computed by :func:`..common.from_loop_response` (shared with the table).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from ...bearing import chain
from ..common import from_loop_response
from . import frequency

def margins(v: Mapping[str, Any], sampled: bool = True, enabled: frozenset | None = None,
            delay: int | None = None) -> dict:
    """Margins of the loop of the ``enabled`` blocks (default: as configured), compute delay as
    set, for the sampled loop (default) or the continuous model (filtered derivative)."""
    enabled = chain.enabled(v) if enabled is None else enabled
    w = frequency.dense_grid(v, sampled, w_min=2 * math.pi * 0.5)
    comp = frequency.sampled(v, w, delay=delay) if sampled else frequency.continuous(v, w)
    out = from_loop_response(w, comp.loop(enabled, float(v["krc"])), comp.dt)
    out["loop"] = ("PID" + "".join(f" + {chain.LAYOUT.block(b).label}" for b in chain.SWITCHABLE if b in enabled)
                   + (" sampled" if sampled else " continuous")
                   + (f", {int(v['compute_delay_samples']) if delay is None else delay}-sample delay" if sampled else ""))
    return out
