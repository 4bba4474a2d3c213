"""Linear analysis of the Hu 2009 table: per-axis poles, stable K_p–K_d map, margins.

Built on the table model (``maglev_core.table``): the decoupled plant of eq. 23–25 in loop
coordinates (z, b·α, a·β) from ``decoupling.modal_plant`` with the pair stiffnesses of
``force_law.linear_stiffness`` (eq. 1 linearised), the first-order current amplifier, the
sensor gain. Per axis, in sensor volts::

    P(s) = k_s·B_jj / ((s² − K_jj)·(τ_a·s + 1))           (current-driven plant, amplifier lag)
    C(s) = K_p + K_i/s + K_d·s/(τ_d·s + 1)                (base gains; set-point weights of
                                                           ``pid_form`` do not move poles)

The sampled loop is the ZOH of P at ``sample_rate_hz`` with the PID as ``table/kernel.py``
runs it: backward-difference filtered derivative, and the integrator updated *after* the
output, so it enters as K_i·h/(z − 1). (The kernel integrates the mechanics with substeps of
semi-implicit Euler; the ZOH here is the exact limit of that.) The fuzzy tuner changes the
gains around the base values every sample; it is nonlinear and not part of this analysis —
the step/push figures compare it with fixed PID in simulation.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import control
import numpy as np

from ..table.decoupling import modal_plant
from ..table.force_law import linear_stiffness, pair_constant
from ..table.simulator import pair_constants
from .margins import from_loop_response
from .loops import mode_table

AXES = ("z", "roll", "pitch")


def axis_plant(v: Mapping[str, Any], j: int) -> control.TransferFunction:
    """Continuous P_j(s): loop output (V) → sensor volts of axis ``j`` (0 z, 1 roll, 2 pitch)."""
    kq = pair_constants(v)
    ki, kx = zip(*(linear_stiffness(k, v["bias_upper_A"], v["bias_lower_A"], v["gap_mm"] * 1e-3) for k in kq))
    b, k = modal_plant(v["a_mm"] * 1e-3, v["b_mm"] * 1e-3, v["mass_kg"], v["J_roll_kg_m2"], v["J_pitch_kg_m2"],
                       v["com_x_mm"] * 1e-3, v["com_y_mm"] * 1e-3, v["payload_kg"], np.array(ki), np.array(kx),
                       v["amp_gain_A_per_V"])
    ks = v["sensor_gain_V_per_mm"] * 1e3
    tau = 1.0 / (2 * math.pi * v["amp_bandwidth_hz"])
    return control.tf([ks * b[j, j]], np.polymul([1.0, 0.0, -k[j, j]], [tau, 1.0]))


def pid_continuous(kp, ki, kd, v) -> control.TransferFunction:
    s = control.tf("s")
    tau = 1.0 / (2 * math.pi * v["kd_filter_hz"])
    return kp + ki / s + kd * s / (tau * s + 1)


def pid_sampled_parts(v, dt) -> tuple[control.TransferFunction, control.TransferFunction, control.TransferFunction]:
    """Unit-gain P, I, D parts of the kernel's discrete PID (sum = C(z) for K = 1 each)."""
    tau = 1.0 / (2 * math.pi * v["kd_filter_hz"])
    alpha = tau / (tau + dt)
    z = control.tf([1.0, 0.0], [1.0], dt)
    return (control.tf([1.0], [1.0], dt), dt / (z - 1), (1.0 / (tau + dt)) * (z - 1) / (z - alpha))


def gains(v, axis: str) -> tuple[float, float, float]:
    return v[f"kp_{axis}"], v[f"ki_{axis}"], v[f"kd_{axis}"]


def _char_parts(v, j, dt):
    """Polynomials (den_P·den_C, num_P·P-part, num_P·I-part, num_P·D-part) over the common
    denominator (z − 1)(z − α): χ(z) = D0 + K_p·Np + K_i·Ni + K_d·Nd."""
    pd = control.sample_system(axis_plant(v, j), dt, method="zoh")
    num_p, den_p = np.ravel(pd.num[0][0]), np.ravel(pd.den[0][0])
    tau = 1.0 / (2 * math.pi * v["kd_filter_hz"])
    alpha = tau / (tau + dt)
    common = np.polymul([1.0, -1.0], [1.0, -alpha])
    p_part = common
    i_part = dt * np.array([1.0, -alpha])
    d_part = (1.0 / (tau + dt)) * np.polymul([1.0, -1.0], [1.0, -1.0])
    return (np.polymul(den_p, common), np.polymul(num_p, p_part), np.polymul(num_p, i_part),
            np.polymul(num_p, d_part))


def _padd(*ps):
    n = max(len(p) for p in ps)
    return sum(np.pad(p, (n - len(p), 0)) for p in ps)


def sampled_poles(v, j, kp, ki, kd) -> np.ndarray:
    d0, np_, ni, nd = _char_parts(v, j, 1.0 / v["sample_rate_hz"])
    return np.roots(_padd(d0, kp * np_, ki * ni, kd * nd))


def stable_map(v, j, n: int = 41, kp_max: float | None = None, kd_max: float | None = None) -> dict:
    """Stability of the sampled axis loop on a K_p × K_d grid (K_i at its base value)."""
    kp0, ki0, kd0 = gains(v, AXES[j])
    kp_max = 4.0 * kp0 if kp_max is None else kp_max
    kd_max = 4.0 * kd0 if kd_max is None else kd_max
    kps = np.linspace(0.0, kp_max, n)
    kds = np.linspace(0.0, kd_max, n)
    d0, np_, ni, nd = _char_parts(v, j, 1.0 / v["sample_rate_hz"])
    grid = np.zeros((n, n), dtype=bool)
    for a, kp in enumerate(kps):
        for b, kd in enumerate(kds):
            grid[a, b] = np.max(np.abs(np.roots(_padd(d0, kp * np_, ki0 * ni, kd * nd)))) < 1.0
    return {"kp": kps.tolist(), "kd": kds.tolist(), "ki": ki0, "stable": grid.tolist(),
            "stable_fraction": float(grid.mean())}


def _range_1d(f, base, hi) -> list[float] | None:
    """Stable interval of one gain (others fixed) by grid + bisection on max |z| − 1."""
    from .ranges import stable_interval

    return stable_interval(f, base, np.linspace(0.0, hi, 81))


def axis_report(v, j) -> dict:
    axis = AXES[j]
    kp, ki, kd = gains(v, axis)
    dt = 1.0 / v["sample_rate_hz"]
    p = axis_plant(v, j)
    cl = control.feedback(p * pid_continuous(kp, ki, kd, v), 1)
    cont_poles = control.poles(control.minreal(cl, verbose=False))
    zp = sampled_poles(v, j, kp, ki, kd)
    w = np.geomspace(2 * math.pi * 0.1, math.pi / dt, 3000)
    pd = control.sample_system(p, dt, method="zoh")
    parts = pid_sampled_parts(v, dt)
    z = np.exp(1j * w * dt)
    c = kp * parts[0](z) + ki * parts[1](z) + kd * parts[2](z)
    loop = np.squeeze(pd(z)) * np.squeeze(c)
    d0, np_, ni, nd = _char_parts(v, j, dt)
    marg_fn = lambda kp_, kd_: float(np.max(np.abs(np.roots(_padd(d0, kp_ * np_, ki * ni, kd_ * nd)))) - 1.0)
    return {
        "plant": {"b": float(np.ravel(p.num[0][0])[-1]), "open_loop_poles": np.sort(control.poles(p).real).tolist()},
        "gains": {"kp": kp, "ki": ki, "kd": kd},
        "poles_continuous": mode_table(cont_poles),
        "poles_sampled": mode_table(zp, dt),
        "stable": bool(np.max(np.abs(zp)) < 1.0),
        "margins": from_loop_response(w, loop, dt),
        "kp_range_sampled": _range_1d(lambda g: marg_fn(g, kd), kp, 20.0),
        "kd_range_sampled": _range_1d(lambda g: marg_fn(kp, g), kd, 0.1),
        "map": stable_map(v, j),
    }


def report(v: dict, plots_dir: Path | None) -> dict:
    axes = {axis: axis_report(v, j) for j, axis in enumerate(AXES)}
    worst = min(axes.values(), key=lambda a: -a["margins"]["sensitivity_peak_db"])
    out = {
        "stable": all(a["stable"] for a in axes.values()),
        "poles": {axis: a["poles_sampled"] for axis, a in axes.items()},
        "axes": axes,
        "margins": {k: worst["margins"][k] for k in ("gain_db", "gain_lower_db", "phase_deg",
                                                     "sensitivity_peak_db", "iso_zone")},
        "note": ("base gains; the fuzzy tuner (eq. 26-28) varies them and is nonlinear — compared in "
                 "simulation (figures); decoupling assumed exact (identical pairs, centred CoM)"
                 if not any(v[k] for k in ("pair1_strength_pct", "com_x_mm", "com_y_mm")) else
                 "pair mismatch or CoM offset: only the diagonal of the coupled plant is analysed"),
    }
    if plots_dir is not None:
        from . import plots

        out["plots"] = plots.table_plots(v, plots_dir, axes)
    return out
