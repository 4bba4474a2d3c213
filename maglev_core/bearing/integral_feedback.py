"""Current integral positive feedback C_g(s) = k_g/s of Xu 2017 (eq. 7-8, Fig. 3).

The measured coil current (A) is integrated, multiplied by k_g and *added* to the PID's
input (positive feedback). This reading reproduces the paper's root locus (stable for
0 < k_g < 934, Fig. 4). In steady state the DC coil current is zero and the rotor sits
where the permanent-magnet force carries gravity, x = √2/2·G/(2·k_x).

Discrete form: G[k] = G[k-1] + k_g·h·i[k] (rectangular), clamped to ±limit.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, nogil=True)
def step(i_meas, state, kg_dt, limit):
    """One sample; returns the new integrator output (V) to add to the PID input."""
    state = state + kg_dt * i_meas
    if state > limit:
        return limit
    if state < -limit:
        return -limit
    return state


def sampled_polys(kg: float, dt: float) -> tuple[list, list]:
    """(num, den) in z of :func:`step`: C_g(z) = k_g·h·z/(z − 1)."""
    return [kg * dt, 0.0], [1.0, -1.0]


def transfer_function(kg: float, dt: float):
    """The same law as a python-control discrete transfer function (i → PID input)."""
    import control

    return control.tf(*sampled_polys(kg, dt), dt)


def continuous_transfer_function(kg: float):
    import control

    return kg / control.tf("s")
