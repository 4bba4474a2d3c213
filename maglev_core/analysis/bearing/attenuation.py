"""Attenuation function M_x (Xu 2017 eq. 11) and the regeneration spectrum of the repetitive loop.

With the repetitive controller plugged in (gain k_rc, Fig. 5), the coil current caused by a
disturbance is the one without it times ::

    M_x = (1 − F_L·D) / (1 − [1 − k_rc·C_f·S_i]·F_L·D)                       (eq. 11)

with S_i = G_w/(1 + C_x·G_w) the current per volt at the amplifier input (eq. 11's
C_f·G_w/(1 + C_x·G_w) term, here also with C_g when it is on) and D = e^(−T_p·s) (or the
kernel's fractional delay line, sampled). The paper writes eq. 11 for k_rc = 1; k_rc is kept
explicit here. Eq. 12-13: M_x(jΩ) = 0 because F_L(jΩ)·e^(−jΩT_p) = 1 at the speed itself; at
the higher harmonics |F_L| < 1 leaves a residual.

Regeneration spectrum (the paper's ref. 13): ρ(ω) = |(1 − k_rc·C_f·S_i(jω))·F_L(jω)|. If the
loop without repetitive control is stable and ρ < 1 for all ω > 0, the repetitive loop is
stable for any delay — a *sufficient* condition (ρ(0) = 1 always, since F_L(0) = 1 and
S_i(0) = 0). The exact test is in :mod:`.ranges`.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ...bearing import chain
from ..common import db
from . import frequency

HARMONICS = (1, 2, 3, 4, 5)


def mx(comp: frequency.Components, enabled: frozenset, krc: float) -> np.ndarray:
    """M_x (eq. 11) on the grid of ``comp``."""
    fd = comp.fl * comp.d
    return (1.0 - fd) / comp.rc_characteristic(enabled, krc)


def regeneration(comp: frequency.Components, enabled: frozenset, krc: float) -> np.ndarray:
    """ρ(ω) = |(1 − k_rc·C_f·S_i)·F_L| on the grid of ``comp``."""
    return np.abs((1.0 - comp.rc_return(enabled, krc)) * comp.fl)


def at_harmonics(v: Mapping[str, Any], sampled: bool, orders=HARMONICS) -> list[dict]:
    """|M_x| at 1×…5× the rotor speed (continuous model or the sampled loop)."""
    w = 2.0 * math.pi * v["speed_hz"] * np.asarray(orders, dtype=float)
    comp = frequency.sampled(v, w) if sampled else frequency.continuous(v, w)
    m = np.abs(mx(comp, chain.enabled(v), float(v["krc"])))
    return [{"order": int(h), "f_hz": float(h * v["speed_hz"]), "abs": float(a), "db": db(float(a))}
            for h, a in zip(orders, m)]


def curve(v: Mapping[str, Any], sampled: bool, f_max_hz: float | None = None, n: int = 4000) -> dict:
    """|M_x| over 0 … ``f_max_hz`` (default 5.5× speed) for plots."""
    f_max_hz = 5.5 * v["speed_hz"] if f_max_hz is None else f_max_hz
    f = np.linspace(f_max_hz / n, f_max_hz, n)
    comp = frequency.sampled(v, 2 * np.pi * f) if sampled else frequency.continuous(v, 2 * np.pi * f)
    return {"f_hz": f, "mx_abs": np.abs(mx(comp, chain.enabled(v), float(v["krc"])))}


def regeneration_test(v: Mapping[str, Any], sampled: bool, f_min_hz: float = 1.0) -> dict:
    """Peak of ρ(ω) over f ≥ ``f_min_hz`` and the verdict ρ < 1 (sufficient for stability)."""
    w = frequency.dense_grid(v, sampled, w_min=2 * math.pi * f_min_hz)
    comp = frequency.sampled(v, w) if sampled else frequency.continuous(v, w)
    rho = regeneration(comp, chain.enabled(v), float(v["krc"]))
    j = int(np.argmax(rho))
    ok = bool(rho[j] < 1.0)
    return {
        "peak": float(rho[j]),
        "peak_f_hz": float(w[j] / (2 * math.pi)),
        "below_one": ok,
        "verdict": ("stable for any delay (ρ < 1 for f ≥ %g Hz)" % f_min_hz) if ok else
                   ("inconclusive: ρ = %.3g ≥ 1 at %.1f Hz (sufficient test fails; see ranges.krc)"
                    % (rho[j], w[j] / (2 * math.pi))),
    }
