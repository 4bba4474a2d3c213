"""Stable ranges of k_g (Xu 2017 Fig. 4: 0 < k_g < 934) and of k_rc at the current speed.

Two independent stability tests are used:

* **eigenvalues** of the finite-dimensional closed loops of :mod:`.loops` — the spectral
  abscissa max Re(s) (continuous) or max |z| − 1 (sampled) is a continuous function of the
  gain; its sign changes are bracketed on a grid and refined with ``scipy.optimize.brentq``;
* **argument principle** on the repetitive loop's characteristic function
  χ = 1 − F_L·D·(1 − k_rc·C_f·S_i) (:mod:`.frequency`): the number of its zeros in the right
  half plane (outside the unit circle, sampled) is minus its winding number about 0. This is
  how the continuous repetitive loop, with its exact delay e^(−T_p·s), is tested; it is also
  used for the speed sweep and cross-checks the sampled eigenvalues.

k_g is examined on the loop of Fig. 3/4 (PID + C_g, no repetitive control); k_rc on the
loop as configured (C_g on if ``enable_cg``), at ``speed_hz``.
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping

import numpy as np

from ...bearing import chain
from ..common import stable_interval
from . import frequency, loops

#: models in which each range is evaluated
MODELS = tuple(loops.MODELS)


# ------------------------------------------------------------------------------------ k_g
def kg_margin(v: Mapping[str, Any], model: str) -> Callable[[float], float]:
    """Spectral abscissa of the PID + C_g loop as a function of k_g, in ``model``."""
    loops.model(model)
    enabled = chain.enabled(v, on=("cg",), off=("rc",))
    return lambda kg: loops.stability_abscissa(loops.model_loop(v, model, enabled, kg=kg))


def kg_grid(v: Mapping[str, Any]) -> np.ndarray:
    return np.concatenate([[-50.0, -1.0], np.linspace(1.0, 5000.0, 41)])


def kg_range(v: Mapping[str, Any], model: str = "continuous") -> list[float] | None:
    """Stable [low, high] of k_g (V/(A·s)) around the preset's k_g."""
    return stable_interval(kg_margin(v, model), float(v["kg"]), kg_grid(v))


# ------------------------------------------------------------------------------------ k_rc
def krc_margin_sampled(v: Mapping[str, Any], delay: int, speed_hz: float | None = None) -> Callable[[float], float]:
    """max |z| − 1 of the sampled loop with repetitive control (DC mode excluded) vs k_rc."""
    enabled = chain.enabled(v, on=("rc",))
    return lambda k: loops.stability_abscissa(
        loops.sampled_loop(v, enabled, delay=delay, krc=k, speed_hz=speed_hz))


def unstable_count(comp: frequency.Components, enabled: frozenset, krc: float) -> int:
    """Zeros of χ in the right half plane (continuous) / outside the unit circle (sampled).

    Argument principle on χ̃ = χ·(s + a)/s (continuous) or χ·z/(z − 1) (sampled), which
    removes the structural zero of χ at DC and is analytic and → 1 at infinity; its poles are
    those of S_i, F_L, C_f (stable when the loop without repetitive control is) and, sampled,
    z = 0. Over ω ∈ [0, ∞) (or [0, π/h]) the count is −Δarg/π by conjugate symmetry.
    """
    chi = comp.rc_characteristic(enabled, krc)
    if comp.sampled:
        z = np.exp(1j * comp.w * comp.dt)
        chi = chi * z / (z - 1.0)
    else:
        s = 1j * comp.w
        chi = chi * (s + comp.w[0] * 10.0) / s
    phase = np.unwrap(np.angle(chi))
    return int(round(-(phase[-1] - phase[0]) / math.pi))


def krc_range_frequency(comp: frequency.Components, enabled: frozenset, current: float,
                        grid: np.ndarray | None = None) -> list[float] | None:
    """Stable [low, high] of k_rc by the argument principle (edges bisected)."""
    grid = krc_grid() if grid is None else grid
    return stable_interval(lambda k: unstable_count(comp, enabled, k) - 0.5, current, grid, xtol=1e-4)


def krc_grid() -> np.ndarray:
    return np.concatenate([np.linspace(-1.0, -0.02, 8), [-1e-3, 1e-3], np.linspace(0.02, 5.0, 40)])


def krc_range(v: Mapping[str, Any], model: str = "sampled") -> list[float] | None:
    """Stable [low, high] of k_rc (V/A) at ``speed_hz``; None if the loop without RC is unstable."""
    m = loops.model(model)
    if loops.stability_abscissa(loops.model_loop(v, model, chain.enabled(v, off=("rc",)))) >= 0:
        return None
    if not m.sampled:
        comp = frequency.continuous(v, frequency.dense_grid(v, False), derivative=m.derivative)
        return krc_range_frequency(comp, chain.enabled(v, on=("rc",)), float(v["krc"]))
    return stable_interval(krc_margin_sampled(v, m.delay), float(v["krc"]), krc_grid(), xtol=1e-5)


def all_ranges(v: Mapping[str, Any]) -> dict:
    """``{"kg": {model: [lo, hi]}, "krc": {model: [lo, hi]}}`` for every model in :data:`MODELS`."""
    return {"kg": {m: kg_range(v, m) for m in MODELS},
            "krc": {m: krc_range(v, m) for m in MODELS}}
