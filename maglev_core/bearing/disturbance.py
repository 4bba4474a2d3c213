"""The bearing's disturbances per sample (Xu 2017 eq. 1 and 3), shared by the bearing's kernel
and the whole rotor's: the rotor angle's harmonics and the sensor runout they make.

Runout x_r = Σ_{i=1..3} x_ri·sin(iθ + α_ri) (eq. 3), on Y the same pattern 90° later; with the
coefficients c_i = x_ri·cos α_ri and s_i = x_ri·sin α_ri stored consecutively (c1 c2 c3 s1 s2 s3).
The harmonics come by angle addition from one sin/cos per sample.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, nogil=True)
def harmonics(theta):
    """(cos θ, sin θ, cos 2θ, sin 2θ, cos 3θ, sin 3θ) by angle addition."""
    c1 = math.cos(theta)
    s1 = math.sin(theta)
    c2 = c1 * c1 - s1 * s1
    s2 = 2.0 * s1 * c1
    c3 = c2 * c1 - s2 * s1
    s3 = s2 * c1 + c2 * s1
    return c1, s1, c2, s2, c3, s3


@njit(cache=True, nogil=True)
def runout_xy(co, o, c1, s1, c2, s2, c3, s3):
    """(x_r, y_r) of one sensor whose coefficients c1 c2 c3 s1 s2 s3 start at ``co[o]``."""
    rx = (co[o] * s1 + co[o + 3] * c1 + co[o + 1] * s2 + co[o + 4] * c2
          + co[o + 2] * s3 + co[o + 5] * c3)
    ry = -(co[o] * c1 - co[o + 3] * s1 + co[o + 1] * c2 - co[o + 4] * s2
           + co[o + 2] * c3 - co[o + 5] * s3)
    return rx, ry
