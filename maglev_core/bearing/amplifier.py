"""The power amplifier's current command, i_cmd = clip(k_w·u, ±current_limit) (Xu 2017 G_w's
gain with the limit the paper leaves open), shared by the bearing's and the whole rotor's kernels.
Its lag ω_w/(s + ω_w) is part of the sampled plant."""

from __future__ import annotations

from numba import njit


@njit(cache=True, nogil=True)
def command(u, kw, ilim):
    """(i_cmd, clipped) for controller output ``u``."""
    icmd = kw * u
    if icmd > ilim:
        return ilim, True
    if icmd < -ilim:
        return -ilim, True
    return icmd, False
