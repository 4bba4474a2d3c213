"""Fractional repetitive-control delay in closed form, cheap enough to retune every sample.

``bearing.repetitive.delay_samples`` finds the delay N (samples) at which the Tustin F_L
times the linearly interpolated delay has phase −2π at the rotor speed (eq. 13 for the
sampled loop) with a root finder. Written out, with θ = Ω·h, lag = −arg F_L(e^{jθ}) and
N = n + f: n = ⌊(2π − lag)/θ⌋ and the interpolation phase −atan2(f·sin θ, 1 − f + f·cos θ)
must equal the rest, r = lag − 2π + n·θ, so f = T/(sin θ + T·(1 − cos θ)) with T = tan(−r).
The kernel calls :func:`delay_samples` every sample during a run-up; a test checks it
against the bearing's root finder.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, nogil=True)
def delay_samples(speed_hz, fl_a, fl_b, dt):
    """N for the Tustin low-pass p[k] = a·p[k-1] + b·(d[k] + d[k-1]) at ``speed_hz``."""
    th = 2.0 * math.pi * speed_hz * dt
    c = math.cos(th)
    s = math.sin(th)
    # F_L(e^{jθ}) = b·(1 + e^{-jθ}) / (1 − a·e^{-jθ})
    num_re = fl_b * (1.0 + c)
    num_im = -fl_b * s
    den_re = 1.0 - fl_a * c
    den_im = fl_a * s
    lag = -(math.atan2(num_im, num_re) - math.atan2(den_im, den_re))
    x = (2.0 * math.pi - lag) / th
    n = math.floor(x)
    r = lag - 2.0 * math.pi + n * th          # in (−θ, 0]
    t = math.tan(-r)
    f = t / (s + t * (1.0 - c))
    return n + f
