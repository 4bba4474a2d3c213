"""Root locus of k_g (Xu 2017 Fig. 4): closed-loop poles of PID + C_g as k_g varies.

The closed-loop state matrix of :func:`.loops.continuous_loop` / :func:`.loops.sampled_loop`
is affine in k_g (k_g enters one gain of each realised block once), so it is built twice
with python-control, A(k_g) = A₀ + k_g·A₁, and the locus is the eigenvalues of A(k_g) on a
grid: fast enough for a live dashboard panel (< 100 ms). Sampled poles are shown in the
s-plane as s = ln(z)/h.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ...bearing import chain
from ..common import to_s_plane
from . import loops

def affine_state_matrix(v: Mapping[str, Any], model: str = "continuous") -> tuple[np.ndarray, np.ndarray, float]:
    """(A₀, A₁, dt) with A(k_g) = A₀ + k_g·A₁ for the PID + C_g loop (other blocks as configured,
    no repetitive part) in ``model``."""
    enabled = chain.enabled(v, on=("cg",), off=("rc",))
    l1 = loops.model_loop(v, model, enabled, kg=1.0)
    l2 = loops.model_loop(v, model, enabled, kg=2.0)
    a1 = np.asarray(l2.sys.A) - np.asarray(l1.sys.A)
    return np.asarray(l1.sys.A) - a1, a1, l1.dt


def kg_root_locus(v: Mapping[str, Any], gains: np.ndarray | None = None, model: str = "continuous") -> dict:
    """Locus data for k_g ≥ 0: poles (s-plane) per gain, and the poles at the current k_g.

    Returns ``{"model", "kg": [...], "poles_real": [[...]], "poles_imag": [[...]],
    "current_kg", "current_poles": [[re, im], ...], "unstable_from_kg"}`` where
    ``unstable_from_kg`` is the first grid gain with a right-half-plane pole (None if none).
    """
    gains = np.linspace(0.0, 1500.0, 201) if gains is None else np.asarray(gains, dtype=float)
    a0, a1, dt = affine_state_matrix(v, model)
    poles = np.array([np.sort_complex(to_s_plane(np.linalg.eigvals(a0 + g * a1), dt)) for g in gains])
    cur = to_s_plane(np.linalg.eigvals(a0 + float(v["kg"]) * a1), dt)
    unstable = np.flatnonzero(poles.real.max(axis=1) > 1e-9)
    unstable = unstable[gains[unstable] > 0]
    return {
        "model": model,
        "kg": gains.tolist(),
        "poles_real": poles.real.tolist(),
        "poles_imag": poles.imag.tolist(),
        "current_kg": float(v["kg"]),
        "current_poles": [[float(p.real), float(p.imag)] for p in np.sort_complex(cur)],
        "unstable_from_kg": float(gains[unstable[0]]) if unstable.size else None,
    }
