"""PID controller C_t(s) = k_p + k_I/s + k_D·s of Xu 2017 (Fig. 2), sampled as a DSP runs it.

Discrete form (one call per sample, input e[k] in volts, output in volts)::

    I[k] = I[k-1] + k_I·h·e[k]                               (rectangular integral)
    D[k] = α·D[k-1] + (1−α)·(k_D/h)·(e[k] − e[k-1])          (filtered backward difference)
    u[k] = k_p·e[k] + I[k] + D[k]

with α = τ/(τ+h), τ = 1/(2π·kd_filter_hz). The backward-difference derivative has its
pole at z = α inside the unit circle (a Tustin derivative would put one at z = −1).

Its cut-off is therefore not ``kd_filter_hz`` but :func:`effective_cutoff_hz` = −ln α/(2π·h):
3.0 kHz for the default 5 kHz at 20 kHz (τ = 31.8 µs < h = 50 µs). The matched pole α = e^(−h/τ)
would put it at the parameter's value; it is not applied, because every shipped preset's traces
would change (docs/models.md gives by how much: the paper figures of ``xu2017`` move by ≤ 1.1 %).
The integrator is clamped to ±limit (anti-windup); the law is linear inside the clamp.
"""

from __future__ import annotations

import math

from numba import njit


def coefficients(kp: float, ki: float, kd: float, kd_filter_hz: float, dt: float) -> tuple[float, float, float, float]:
    """Return (k_p, k_I·h, k_D/h, α) for :func:`step`."""
    tau = 1.0 / (2.0 * math.pi * kd_filter_hz)
    return kp, ki * dt, kd / dt, tau / (tau + dt)


def effective_cutoff_hz(kd_filter_hz: float, dt: float) -> float:
    """The cut-off the sampled filter has: its pole z = α as s = ln α/h, in Hz."""
    return -math.log(coefficients(0.0, 0.0, 0.0, kd_filter_hz, dt)[3]) / (2.0 * math.pi * dt)


@njit(cache=True, nogil=True)
def step(e, e_prev, integ, deriv, kp, ki_dt, kd_over_dt, alpha, limit):
    """One sample. Returns (u, integ, deriv)."""
    integ = integ + ki_dt * e
    if integ > limit:
        integ = limit
    elif integ < -limit:
        integ = -limit
    deriv = alpha * deriv + (1.0 - alpha) * kd_over_dt * (e - e_prev)
    return kp * e + integ + deriv, integ, deriv


def sampled_polys(kp: float, ki: float, kd: float, kd_filter_hz: float, dt: float) -> tuple[list, list]:
    """(num, den) in z of the law :func:`step` runs (inside the clamp)::

        C_t(z) = k_p + k_I·h·z/(z − 1) + (1 − α)·(k_D/h)·(z − 1)/(z − α)
    """
    kp_, ki_dt, kd_over_dt, alpha = coefficients(kp, ki, kd, kd_filter_hz, dt)
    c = (1 - alpha) * kd_over_dt
    if ki_dt == 0.0:        # no integrator: no pole at z = 1 (a constant state, not a mode)
        return [kp_ + c, -kp_ * alpha - c], [1.0, -alpha]
    if c == 0.0:            # no derivative
        return [kp_ + ki_dt, -kp_], [1.0, -1.0]
    # over (z − 1)(z − α) = z² − (1 + α)z + α
    num = [kp_ + ki_dt + c, -kp_ * (1 + alpha) - ki_dt * alpha - 2 * c, kp_ * alpha + c]
    return num, [1.0, -(1 + alpha), alpha]


def transfer_function(kp: float, ki: float, kd: float, kd_filter_hz: float, dt: float):
    """The same law as a python-control discrete transfer function (e → u)."""
    import control

    return control.tf(*sampled_polys(kp, ki, kd, kd_filter_hz, dt), dt)


def continuous_transfer_function(kp: float, ki: float, kd: float, kd_filter_hz: float | None = None):
    """C_t(s); with ``kd_filter_hz`` the derivative is k_D·s/(τs+1), without it ideal."""
    import control

    s = control.tf("s")
    deriv = kd * s if kd_filter_hz is None else kd * s / (s / (2 * math.pi * kd_filter_hz) + 1)
    return kp + ki / s + deriv
