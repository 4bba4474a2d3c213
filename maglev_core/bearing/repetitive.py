"""Plug-in repetitive controller of Xu 2017 (Fig. 5, eq. 9-14).

Error e = −i (the measured coil current; the target is zero current at every speed
harmonic). Internal model with the low-pass F_L inside the delay loop::

    q = e + p,   p = F_L · e^(−T_p·s) · q        ⇒   p/e = F_L e^(−T_p s) / (1 − F_L e^(−T_p s))

and the output u_rc = k_rc · C_f(s) · p is added to the amplifier command, with

    F_L(s) = ω_L/(s + ω_L)                      (eq. 9)
    C_f(s) = (s + ω_w)/(k_op·s + ω_w)           (eq. 10, phase lead for the amplifier lag)
    T_p = 2π/Ω · [1 − arctan(Ω/ω_L)/(2π)]       (eq. 14, from F_L(jΩ)·e^(−jΩT_p) = 1, eq. 13)

Sampled implementation (what this module's :func:`step` runs): F_L and C_f by Tustin
(:func:`maglev_core.discretise.tustin`, scipy's formula); the delay is a ring buffer read
with linear interpolation at a *fractional* number of samples N, chosen by
:func:`delay_samples` so that the discrete F_L times the interpolated delay has phase exactly −2π at the rotor speed (rounding N to a
whole number leaves a phase error that grows with harmonic order). N is recomputed whenever
the speed changes. Because F_L(0) = 1 the loop also integrates DC: alone, without C_g, it
ramps against gravity.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numba import njit
from scipy.optimize import brentq

from ..discretise import tustin

#: lowest rotor speed the delay line is sized for (the speed_hz range starts here)
MIN_SPEED_HZ = 10.0


def delay_seconds_continuous(speed_hz: float, omega_L: float) -> float:
    """T_p of eq. 14 (continuous time)."""
    w = 2.0 * math.pi * speed_hz
    return 2.0 * math.pi / w * (1.0 - math.atan(w / omega_L) / (2.0 * math.pi))


@lru_cache(maxsize=512)   # pure in its float arguments; the verdict asks for it at every call
def lowpass_coefficients(omega_L: float, dt: float) -> tuple[float, float]:
    """(a, b) of the Tustin F_L: p[k] = a·p[k-1] + b·(d[k] + d[k-1])."""
    num, den = tustin([omega_L], [1.0, omega_L], dt)
    return -den[1] / den[0], num[0] / den[0]


@lru_cache(maxsize=512)   # pure in its float arguments; the verdict asks for it at every call
def lead_coefficients(omega_w: float, kop: float, dt: float) -> tuple[float, float, float]:
    """(b0, b1, a1) of the Tustin C_f: y[k] = b0·x[k] + b1·x[k-1] − a1·y[k-1]."""
    num, den = tustin([1.0, omega_w], [kop, omega_w], dt)
    return num[0] / den[0], num[1] / den[0], den[1] / den[0]


def _lowpass_response(omega_L: float, dt: float, w: float) -> complex:
    a, b = lowpass_coefficients(omega_L, dt)
    zi = np.exp(-1j * w * dt)
    return b * (1 + zi) / (1 - a * zi)


def _interp_delay_response(n_delay: float, w: float, dt: float) -> complex:
    n = math.floor(n_delay)
    f = n_delay - n
    th = w * dt
    return ((1 - f) + f * np.exp(-1j * th)) * np.exp(-1j * n * th)


@lru_cache(maxsize=512)   # pure in its float arguments; the verdict asks for it at every call
def delay_samples(speed_hz: float, omega_L: float, dt: float) -> float:
    """Fractional delay N (samples) with arg[F_L(z)·D_N(z)] = −2π at z = e^(jΩh).

    D_N is the linearly interpolated delay the kernel implements; this is eq. 13 for the
    sampled loop.
    """
    w = 2.0 * math.pi * speed_hz
    th = w * dt
    lag = -np.angle(_lowpass_response(omega_L, dt, w))  # > 0
    guess = (2.0 * math.pi - lag) / th

    def phase_error(n_delay: float) -> float:
        n = math.floor(n_delay)
        f = n_delay - n
        interp = -n * th + np.angle((1 - f) + f * np.exp(-1j * th))
        return interp - lag + 2.0 * math.pi

    return float(brentq(phase_error, guess - 1.0, guess + 1.0, xtol=1e-10))


def buffer_length(dt: float) -> int:
    """Ring-buffer length that holds one revolution at :data:`MIN_SPEED_HZ`."""
    return int(math.ceil(1.0 / (MIN_SPEED_HZ * dt))) + 4


@njit(cache=True, nogil=True)
def step(e, buf, widx, n_delay, p_prev, d_prev, fl_a, fl_b, limit):
    """One sample of the internal model. Returns (p, d): the output and the delayed input.

    ``buf`` holds q[k-j] at index (widx - j) mod len(buf); q[k] is written at ``widx``.
    """
    size = buf.size
    n = int(n_delay)
    f = n_delay - n
    j0 = widx - n
    if j0 < 0:
        j0 += size
    j1 = j0 - 1 if j0 > 0 else size - 1
    d = (1.0 - f) * buf[j0] + f * buf[j1]
    p = fl_a * p_prev + fl_b * (d + d_prev)
    q = e + p
    if q > limit:
        q = limit
    elif q < -limit:
        q = -limit
    buf[widx] = q
    return p, d


@njit(cache=True, nogil=True)
def lead_step(x, x_prev, y_prev, b0, b1, a1):
    """One sample of the Tustin phase lead C_f."""
    return b0 * x + b1 * x_prev - a1 * y_prev


@njit(cache=True, nogil=True)
def plug_in_step(i, buf, widx, n_delay, p_prev, d_prev, lead_x, lead_y, krc, fl_a, fl_b, b0, b1, a1, limit):
    """One sample of one channel's whole plug-in path k_rc·C_f·R(−i): the internal model
    (:func:`step`), the gain, the lead (:func:`lead_step`), clamped at ±``limit``.
    Returns (y, p, d, x_lead): the output, the internal model's (p, d) and the lead's input."""
    p, d = step(-i, buf, widx, n_delay, p_prev, d_prev, fl_a, fl_b, limit)
    x_lead = krc * p
    y = lead_step(x_lead, lead_x, lead_y, b0, b1, a1)
    if y > limit:
        y = limit
    elif y < -limit:
        y = -limit
    return y, p, d, x_lead


def internal_model_tf(speed_hz: float, omega_L: float, dt: float):
    """Discrete p/e = F_L·D_N/(1 − F_L·D_N) as a python-control transfer function."""
    import control

    n_delay = delay_samples(speed_hz, omega_L, dt)
    n = math.floor(n_delay)
    f = n_delay - n
    a, b = lowpass_coefficients(omega_L, dt)
    z = control.tf([1.0, 0.0], [1.0], dt)
    fl = b * (z + 1) / (z - a)
    zn = control.tf([1.0], [1.0] + [0.0] * n, dt)  # z^-n
    loop = fl * ((1 - f) * zn + f * zn / z)
    return control.feedback(loop, 1, sign=1)


def lead_polys(omega_w: float, kop: float, dt: float) -> tuple[list, list]:
    """(num, den) in z of the Tustin C_f that :func:`lead_step` runs."""
    b0, b1, a1 = lead_coefficients(omega_w, kop, dt)
    return [b0, b1], [1.0, a1]


def lead_tf(omega_w: float, kop: float, dt: float):
    import control

    return control.tf(*lead_polys(omega_w, kop, dt), dt)


def internal_model_ss(speed_hz: float, omega_L: float, dt: float):
    """Discrete p/e of :func:`step` as a python-control state space (same law as
    :func:`internal_model_tf`, but without high-degree polynomials).

    State ``[q[k-1], …, q[k-n-1], p[k-1], d[k-1]]`` with n = ⌊N⌋; at sample k
    ``d = (1-f)·q[k-n] + f·q[k-n-1]``, ``p = a·p[k-1] + b·(d + d[k-1])``, ``q = e + p``,
    output p (no feedthrough, since n ≥ 1). The clamp on q is left out (linear model).
    """
    import control

    n_delay = delay_samples(speed_hz, omega_L, dt)
    n = math.floor(n_delay)
    f = n_delay - n
    a, b = lowpass_coefficients(omega_L, dt)
    size = n + 3
    iq, ip, id_ = 0, n + 1, n + 2          # q[k-1-j] at iq + j
    d_row = np.zeros(size)
    d_row[iq + n - 1] += 1.0 - f           # q[k-n]
    d_row[iq + n] += f                     # q[k-n-1]
    p_row = b * d_row
    p_row[ip] += a
    p_row[id_] += b
    A = np.zeros((size, size))
    A[iq] = p_row                          # q[k] = p[k] + e[k]
    for j in range(1, n + 1):
        A[iq + j, iq + j - 1] = 1.0        # shift the delay line
    A[ip] = p_row
    A[id_] = d_row
    B = np.zeros((size, 1))
    B[iq, 0] = 1.0
    return control.ss(A, B, p_row[np.newaxis, :], np.zeros((1, 1)), dt)


def delay_response(n_delay: float, w, dt: float):
    """Frequency response of the kernel's linearly interpolated delay of ``n_delay`` samples."""
    return _interp_delay_response(n_delay, np.asarray(w, dtype=float), dt)


def lowpass_polys(omega_L: float, dt: float) -> tuple[list, list]:
    """(num, den) in z of the Tustin F_L that :func:`step` runs."""
    a, b = lowpass_coefficients(omega_L, dt)
    return [b, b], [1.0, -a]


def lowpass_tf(omega_L: float, dt: float):
    """The Tustin F_L that :func:`step` runs, as a python-control transfer function."""
    import control

    return control.tf(*lowpass_polys(omega_L, dt), dt)


def continuous_lowpass_tf(omega_L: float):
    """F_L(s) = ω_L/(s+ω_L) (eq. 9)."""
    import control

    return control.tf([omega_L], [1.0, omega_L])


def continuous_lead_tf(omega_w: float, kop: float):
    """C_f(s) = (s+ω_w)/(k_op·s+ω_w) (eq. 10)."""
    import control

    return control.tf([1.0, omega_w], [kop, omega_w])
