"""Frequency responses of the bearing loop, continuous and sampled, from the model's own blocks.

All responses are evaluated on a grid of angular frequencies ω (rad/s): at s = jω for the
continuous model, at z = e^(jωh) for the sampled one. The loop is broken at the amplifier
input u (the controller output, where ISO 14839-3 measures the sensitivity)::

    L0  = k_s·C_t·P_x − C_t·C_g·P_i                 PID (+ C_g), no repetitive part
    L   = L0 + k_rc·C_f·R·P_i,  R = F_L·D/(1 − F_L·D)   with the plug-in repetitive controller
    S_i = P_i/(1 + L0)                              i per volt injected at u (the RC's plant)

where P_x, P_i are x/u and i/u of the plant (with the amplifier G_w), D the delay
e^(−T_p·s) (eq. 14) or the kernel's fractional, interpolated delay line. The continuous
delay is evaluated exactly (no Padé approximation).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import control
import numpy as np

from ...bearing import integral_feedback, pid, repetitive
from . import loops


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


@dataclass
class Components:
    """Responses of every block on one frequency grid ``w`` (rad/s)."""

    w: np.ndarray
    px: np.ndarray       # x/u, m/V
    pi: np.ndarray       # i/u, A/V
    ct: np.ndarray       # PID
    cg: np.ndarray       # C_g (k_g/s or its sampled form)
    fl: np.ndarray       # F_L
    cf: np.ndarray       # C_f
    d: np.ndarray        # delay of the repetitive loop
    ks: float
    sampled: bool
    dt: float = 0.0      # sample period (0: continuous)

    def l0(self, cg: bool = True) -> np.ndarray:
        """Loop gain at u without repetitive control."""
        out = self.ks * self.ct * self.px
        if cg:
            out = out - self.ct * self.cg * self.pi
        return out

    def si(self, cg: bool = True) -> np.ndarray:
        """S_i = P_i/(1 + L0): current per volt injected at the amplifier input."""
        return self.pi / (1.0 + self.l0(cg))

    def internal_model(self) -> np.ndarray:
        fd = self.fl * self.d
        return fd / (1.0 - fd)

    def loop(self, cg: bool, rc: bool, krc: float) -> np.ndarray:
        """Full loop gain L at u."""
        out = self.l0(cg)
        if rc:
            out = out + krc * self.cf * self.internal_model() * self.pi
        return out

    def rc_characteristic(self, cg: bool, krc: float) -> np.ndarray:
        """χ = 1 − F_L·D·(1 − k_rc·C_f·S_i): its zeros are the poles of the repetitive loop."""
        return 1.0 - self.fl * self.d * (1.0 - krc * self.cf * self.si(cg))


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
    return Components(w, p[0], p[1], ct, cgr, fl, cf, np.exp(-s * tp), v["sensor_gain_V_per_m"], False)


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
    return Components(w, p[0], p[1], ct, cgr, fl, cf, d, v["sensor_gain_V_per_m"], True, dt)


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
