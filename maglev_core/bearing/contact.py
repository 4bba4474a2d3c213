"""The backup bearing's contact law, shared by the bearing's kernel and the whole rotor's (one
call per backup plane).

Beyond the radial clearance c the rotor meets a spring-damper, F_n = k_c·(r − c) + c_c·ṙ
(only while it pushes, F_n > 0), and Coulomb friction μ·F_n against the whirl (tangential)
velocity, capped so that within one sample it can stop but never reverse the whirl:
|F_t| ≤ ½·m·|v_t|/h. The rotor's spin is not modelled in the contact. Written by hand: a
nonlinear force the sampled loops evaluate every sample.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, nogil=True)
def force(dx, dy, vx, vy, clear, kc, cc, mu, m, dt):
    """Contact force on the rotor at displacement (dx, dy) moving at (vx, vy). Returns
    (F_x, F_y, touching): touching means beyond the clearance, pushing or not."""
    r2 = dx * dx + dy * dy
    if r2 <= clear * clear:
        return 0.0, 0.0, False
    r = math.sqrt(r2)
    nx = dx / r
    ny = dy / r
    vr = vx * nx + vy * ny
    fn = kc * (r - clear) + cc * vr
    if fn <= 0.0:
        return 0.0, 0.0, True
    vt = -vx * ny + vy * nx
    ft = min(mu * fn, 0.5 * m * abs(vt) / dt)
    if vt < 0.0:
        ft = -ft
    return -fn * nx + ft * ny, -fn * ny - ft * nx, True
