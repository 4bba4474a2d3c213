"""Frequency responses of the bearing loop, continuous and sampled, from the model's own blocks.

All responses are evaluated on a grid of angular frequencies ω (rad/s): at s = jω for the
continuous model, at z = e^(jωh) for the sampled one. The loop is broken at the amplifier
input u (the controller output, where ISO 14839-3 measures the sensitivity)::

    L0  = N·(k_s·C_t·P_x − C_t·C_g·P_i)             PID (+ C_g), no repetitive part
    L   = L0 + k_rc·N·C_f·R·P_i,  R = F_L·D/(1 − F_L·D) with the plug-in repetitive controller
    S_i = P_i/(1 + L0)                              i per volt injected at u (the RC's plant)

N is the product of the enabled series blocks on u (chain.py; none today: N = 1). Every
function takes the ``enabled`` set of switchable blocks (``chain.enabled(values)``).

where P_x, P_i are x/u and i/u of the plant (with the amplifier G_w), D the delay
e^(−T_p·s) (eq. 14) or the kernel's fractional, interpolated delay line. The continuous
delay is evaluated exactly (no Padé approximation).
"""

from __future__ import annotations

from typing import Any, Mapping

import control
import numpy as np

from ...bearing import integral_feedback, pid, repetitive
from . import loops
from .components import Components, series_blocks

__all__ = ["Components", "continuous", "sampled", "retune", "dense_grid"]


def _ss_response(sys: control.StateSpace, pts: np.ndarray) -> np.ndarray:
    """C·(pI − A)⁻¹·B + D for a small state space at every point (batched); shape (n_out, n_pts)."""
    a, b, c, d = (np.asarray(m, dtype=complex) for m in (sys.A, sys.B, sys.C, sys.D))
    n = a.shape[0]
    m = pts[:, None, None] * np.eye(n)[None] - a[None]
    x = np.linalg.solve(m, np.broadcast_to(b[:, :1], (pts.size, n, 1)))
    return (c @ x)[..., 0].T + d[:, :1]


def _tf_response(tf: control.TransferFunction, pts: np.ndarray) -> np.ndarray:
    num = np.asarray(tf.num[0][0], dtype=float)
    den = np.asarray(tf.den[0][0], dtype=float)
    return np.polyval(num, pts) / np.polyval(den, pts)


def _response(sys, pts: np.ndarray) -> np.ndarray:
    """Frequency response of a SISO transfer function or state space at ``pts``."""
    if isinstance(sys, control.TransferFunction):
        return _tf_response(sys, pts)
    return _ss_response(control.ss(sys), pts)[0]


def continuous(v: Mapping[str, Any], w: np.ndarray, derivative: str = loops.FILTERED,
               kg: float | None = None, speed_hz: float | None = None) -> Components:
    """Continuous-time responses at s = jω (delay T_p of eq. 14, exact)."""
    w = np.asarray(w, dtype=float)
    s = 1j * w
    kg = v["kg"] if kg is None else kg
    speed_hz = v["speed_hz"] if speed_hz is None else speed_hz
    p = _ss_response(loops.plant_continuous(v), s)
    fc = None if derivative == loops.IDEAL else v["kd_filter_hz"]
    ct = _tf_response(pid.continuous_transfer_function(v["kp"], v["ki"], v["kd"], fc), s)
    cgr = _tf_response(integral_feedback.continuous_transfer_function(kg), s) if kg else np.zeros_like(s)
    fl = _tf_response(repetitive.continuous_lowpass_tf(v["omega_L_rad_s"]), s)
    cf = _tf_response(repetitive.continuous_lead_tf(v["amp_bandwidth_rad_s"], v["kop"]), s)
    tp = repetitive.delay_seconds_continuous(speed_hz, v["omega_L_rad_s"])
    vs = {**v, "speed_hz": speed_hz}
    post = {b.name: _response(b.continuous_tf(vs), s) for b in series_blocks()}
    return Components(w, p[0], p[1], ct, cgr, fl, cf, np.exp(-s * tp), v["sensor_gain_V_per_m"], False,
                      post=post)


def sampled(v: Mapping[str, Any], w: np.ndarray, delay: int | None = None, kg: float | None = None,
            speed_hz: float | None = None) -> Components:
    """Sampled-loop responses at z = e^(jωh), with the kernel's blocks."""
    w = np.asarray(w, dtype=float)
    dt = 1.0 / v["sample_rate_hz"]
    z = np.exp(1j * w * dt)
    kg = v["kg"] if kg is None else kg
    speed_hz = v["speed_hz"] if speed_hz is None else speed_hz
    delay = int(v["compute_delay_samples"]) if delay is None else int(delay)
    p = _ss_response(loops.plant_sampled(v, dt, delay), z)
    ct = _tf_response(pid.transfer_function(v["kp"], v["ki"], v["kd"], v["kd_filter_hz"], dt), z)
    cgr = _tf_response(integral_feedback.transfer_function(kg, dt), z)
    fl = _tf_response(repetitive.lowpass_tf(v["omega_L_rad_s"], dt), z)
    cf = _tf_response(repetitive.lead_tf(v["amp_bandwidth_rad_s"], v["kop"], dt), z)
    n_delay = repetitive.delay_samples(speed_hz, v["omega_L_rad_s"], dt)
    d = repetitive.delay_response(n_delay, w, dt)
    comp = Components(w, p[0], p[1], ct, cgr, fl, cf, d, v["sensor_gain_V_per_m"], True, dt)
    retune(comp, v, speed_hz, delay_too=False)
    return comp


def retune(comp: Components, v: Mapping[str, Any], speed_hz: float, delay_too: bool = True) -> None:
    """Move a sampled ``comp`` to another rotor speed: the repetitive delay (eq. 14) and the
    series blocks on u (a notch may track the speed) are recomputed, nothing else."""
    dt = comp.dt
    if delay_too:
        comp.d = repetitive.delay_response(repetitive.delay_samples(speed_hz, v["omega_L_rad_s"], dt), comp.w, dt)
    z = np.exp(1j * comp.w * dt)
    vs = {**v, "speed_hz": speed_hz}
    comp.post = {b.name: _response(b.sampled_tf(vs, dt), z) for b in series_blocks()}


def dense_grid(v: Mapping[str, Any], sampled_loop: bool, w_min: float = 0.5,
               per_harmonic: int = 64, speed_hz: float | None = None, w_max: float | None = None,
               n_log: int = 800) -> np.ndarray:
    """Grid fine enough to follow the delay's phase: ``per_harmonic`` points per 2π/T_p,
    up to the Nyquist frequency (sampled) or 30·ω_L (continuous); ``n_log`` log-spaced points
    below 1× resolve slow modes near the imaginary axis."""
    speed_hz = v["speed_hz"] if speed_hz is None else speed_hz
    w1 = 2 * np.pi * speed_hz
    if w_max is None:
        w_max = np.pi * v["sample_rate_hz"] if sampled_loop else 30.0 * max(v["omega_L_rad_s"], v["amp_bandwidth_rad_s"])
    low = np.geomspace(w_min, w1, n_log, endpoint=False)
    high = np.arange(w1, w_max, w1 / per_harmonic)
    return np.concatenate([low, high, [w_max]])
