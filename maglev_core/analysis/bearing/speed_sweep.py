"""Rotor speeds at which the repetitive controller, as set, keeps the sampled loop stable.

The delay line length N (eq. 14, fractional, retuned with the speed) is the only thing that
changes with the speed. For each speed the sampled loop is tested by the argument principle
on χ = 1 − F_L·D_N·(1 − k_rc·C_f·S_i) (:func:`.ranges.unstable_count`): the blocks' responses
are computed once on a grid fine enough for the longest delay, only D_N is recomputed. Band
edges are bisected to ``tol_hz``. The test agrees with the closed-loop eigenvalues
(tests/test_analysis_ranges.py).
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ...bearing import chain
from ...bearing.params import SPACE
from ..common import stable_bands
from . import frequency, loops, ranges


def sweep(v: Mapping[str, Any], speeds_hz: np.ndarray | None = None, tol_hz: float = 0.25,
          delay: int | None = None) -> dict:
    """Stable speed bands of the sampled loop with repetitive control at the set k_rc.

    Returns ``{"bands_hz": [[lo, hi], ...], "speeds_hz": [...], "stable": [...]}``; bands
    are empty when the loop without repetitive control is itself unstable.
    """
    p = SPACE["speed_hz"]
    speeds = np.arange(p.low, p.high + 1e-9, 5.0) if speeds_hz is None else np.asarray(speeds_hz, float)
    enabled = chain.enabled(v, on=("rc",))
    krc = float(v["krc"])
    delay = int(v["compute_delay_samples"]) if delay is None else int(delay)
    if loops.stability_abscissa(loops.sampled_loop(v, enabled - {"rc"}, delay=delay)) >= 0:
        return {"bands_hz": [], "speeds_hz": speeds.tolist(), "stable": [False] * len(speeds)}
    w = frequency.dense_grid(v, True, speed_hz=float(speeds.min()), per_harmonic=48)
    comp = frequency.sampled(v, w, delay=delay)

    def ok(speed: float) -> bool:
        frequency.retune(comp, v, speed)
        return ranges.unstable_count(comp, enabled, krc) == 0

    bands, flags = stable_bands(ok, speeds, tol_hz)
    return {"bands_hz": bands, "speeds_hz": speeds.tolist(), "stable": flags}
