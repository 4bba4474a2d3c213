"""Notch filter on the bearing controller's output (a standard AMB controller part; not in Xu 2017).

Continuous law, centre ω₀ = 2π·f₀, width B (Hz), depth D (dB at the centre)::

    N(s) = (s² + 2·ζ_z·ω₀·s + ω₀²) / (s² + 2·ζ_p·ω₀·s + ω₀²),   ζ_p = B/(2·f₀),  ζ_z = ζ_p·10^(−D/20)

so |N(jω₀)| = ζ_z/ζ_p = 10^(−D/20) and N(0) = N(∞) = 1. The centre is ``notch_hz`` or, when
``notch_track_order`` k > 0, k × the rotor speed (retuned whenever the speed changes). It is
capped at 0.45× the sample rate (the Tustin map needs f₀ below Nyquist).

Sampled law (what :func:`step` runs): Tustin with the frequency prewarped at ω₀, so the
sampled notch has exactly the set depth at exactly f₀; a biquad in transposed direct form II::

    y = b0·x + s1;   s1 ← b1·x − a1·y + s2;   s2 ← b2·x − a2·y

Bumpless: switching on starts the filter at the steady state of its present input (output =
input at that sample), and the output fades between u and N(u) over :data:`FADE_S`
(``u + m·(N(u) − u)``, m ramping 0 ↔ 1), on switch-on and switch-off alike.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

from numba import njit

#: fade time of the switch-on / switch-off blend, s
FADE_S = 0.02
#: highest centre frequency, as a fraction of the sample rate
MAX_CENTRE_FRACTION = 0.45


def centre_hz(v: Mapping[str, Any], dt: float | None = None) -> float:
    """Centre frequency f₀: ``notch_hz`` or ``notch_track_order`` × ``speed_hz`` (capped below Nyquist)."""
    k = float(v["notch_track_order"])
    f0 = k * float(v["speed_hz"]) if k > 0 else float(v["notch_hz"])
    return min(f0, MAX_CENTRE_FRACTION / dt) if dt else f0


def _polys(v: Mapping[str, Any], f0: float) -> tuple[list[float], list[float]]:
    w0 = 2.0 * math.pi * f0
    zp = float(v["notch_width_hz"]) / (2.0 * f0)
    zz = zp * 10.0 ** (-float(v["notch_depth_db"]) / 20.0)
    return [1.0, 2.0 * zz * w0, w0 * w0], [1.0, 2.0 * zp * w0, w0 * w0]


def coefficients(v: Mapping[str, Any], dt: float) -> tuple[float, float, float, float, float, float]:
    """(b0, b1, b2, a1, a2, fade step) of the prewarped Tustin biquad (a0 = 1)."""
    return (*biquad.py_func(centre_hz(v, dt), float(v["notch_width_hz"]), float(v["notch_depth_db"]), dt),
            dt / FADE_S)


@njit(cache=True, nogil=True)
def biquad(f0, width_hz, depth_db, dt):
    """(b0, b1, b2, a1, a2): :func:`_polys`'s N(s) at centre ``f0`` by Tustin prewarped at ω₀.
    Compiled, so that a kernel can retune a speed-tracking notch every sample (the rotor's
    run-up); :func:`coefficients` runs the same lines in Python."""
    w0 = 2.0 * math.pi * f0
    zp = width_hz / (2.0 * f0)
    zz = zp * 10.0 ** (-depth_db / 20.0)
    n0, n1, n2 = 1.0, 2.0 * zz * w0, w0 * w0
    d0, d1, d2 = 1.0, 2.0 * zp * w0, w0 * w0
    k = w0 / math.tan(0.5 * w0 * dt)          # s = k·(z − 1)/(z + 1), exact at ω₀
    kk = k * k
    den = d0 * kk + d1 * k + d2
    b0 = (n0 * kk + n1 * k + n2) / den
    b1 = 2.0 * (n2 - n0 * kk) / den
    b2 = (n0 * kk - n1 * k + n2) / den
    a1 = 2.0 * (d2 - d0 * kk) / den
    a2 = (d0 * kk - d1 * k + d2) / den
    return b0, b1, b2, a1, a2


def continuous_tf(v: Mapping[str, Any]):
    """N(s) as a python-control transfer function."""
    import control

    num, den = _polys(v, centre_hz(v))
    return control.tf(num, den)


def sampled_polys(v: Mapping[str, Any], dt: float) -> tuple[list, list]:
    """(num, den) in z of the biquad :func:`step` runs."""
    b0, b1, b2, a1, a2, _ = coefficients(v, dt)
    return [b0, b1, b2], [1.0, a1, a2]


def sampled_tf(v: Mapping[str, Any], dt: float):
    """The biquad :func:`step` runs, as a python-control discrete transfer function."""
    import control

    return control.tf(*sampled_polys(v, dt), dt)


@njit(cache=True, nogil=True)
def step(x, s1, s2, b0, b1, b2, a1, a2):
    """One sample of the biquad. Returns (y, s1, s2)."""
    y = b0 * x + s1
    return y, b1 * x - a1 * y + s2, b2 * x - a2 * y


@njit(cache=True, nogil=True)
def steady_state(x, b0, b1, b2, a1, a2):
    """(s1, s2) at which a constant input ``x`` gives output ``x`` (N(1) = 1): the bumpless start."""
    return (1.0 - b0) * x, (b2 - a2) * x


@njit(cache=True, nogil=True)
def fade(switch_on, mix, dmix):
    """One sample of the switch-on / switch-off blend weight m (0 ↔ 1 by ``dmix`` per sample).
    Returns (m, start): ``start`` when the filter starts fresh this sample (m was 0)."""
    if switch_on:
        return min(1.0, mix + dmix), mix <= 0.0
    if mix > 0.0:
        return max(0.0, mix - dmix), False
    return mix, False


@njit(cache=True, nogil=True)
def channel(u, start, mix, s1, s2, b0, b1, b2, a1, a2):
    """One channel's notched output u + m·(N(u) − u); a fresh start begins at u's steady state.
    Returns (output, s1, s2)."""
    if start:
        s1, s2 = steady_state(u, b0, b1, b2, a1, a2)
    y, s1, s2 = step(u, s1, s2, b0, b1, b2, a1, a2)
    return u + mix * (y - u), s1, s2
