"""The ``maglev analyze`` report of the Hu 2009 table: per-axis poles, stable K_p–K_d map, margins
(assembles :mod:`.loops` and the shared :mod:`..common`)."""

from __future__ import annotations

import math
from pathlib import Path

import control
import numpy as np

from ..common import from_loop_response, mode_table, stable_interval
from .loops import AXES, char_parts, poly_add, axis_plant, gains, pid_continuous, pid_sampled_parts, sampled_poles, stable_map


def _range_1d(f, base, hi) -> list[float] | None:
    """Stable interval of one gain (others fixed) by grid + bisection on max |z| − 1."""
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
    d0, np_, ni, nd = char_parts(v, j, dt)
    marg_fn = lambda kp_, kd_: float(np.max(np.abs(np.roots(poly_add(d0, kp_ * np_, ki * ni, kd_ * nd)))) - 1.0)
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
    from ..common import progress

    progress("per-axis poles, margins and K_p–K_d maps")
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
