"""Sampled closed loop of the whole rotor, as the rotor kernel runs it (linear part).

Plant: ``rotor.model.discretize`` at the speed (12 states), input i_cmd = k_w·u per channel
(optionally one sample later), outputs the four sensor-plane displacements (turned into the
bearing planes' by ``model.sensor_map`` when ``sensor_transform``, as the kernel) and the four
currents. Controller: four copies of the bearing's per-channel sampled controller
(``analysis.bearing.loops.controller_sampled`` folded over the bearing's chain
(``bearing.chain``): PID, C_g, repetitive + C_f, notch, the very blocks the kernel runs) on
[displacement, current] of their channel, plus the cross-feedback block
(``rotor.cross_feedback``; its filtered rate realised as its difference equation, scaled by Ω).
Assembled with NumPy (block matrices), because the Campbell diagram needs it at many speeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ...bearing import chain, pid
from ...rotor import cross_feedback, model
from ..bearing import loops


@dataclass(frozen=True)
class RotorLoop:
    a: np.ndarray          # closed-loop state matrix (sampled)
    b_force: np.ndarray    # generalised forces [F_x, F_y, M_x, M_y] → state
    b_runout: np.ndarray   # sensor runout (m, channel order) → state
    b_u: np.ndarray        # a voltage added to each channel's u where the RC output enters → state
    n_plant: int           # the first 12 states are the plant's [q, q̇, i]
    dt: float
    speed_hz: float


def runs_notch() -> bool:
    """Whether the rotor kernel runs the bearing's notch (``rotor.params.NOT_RUN`` says which
    bearing Params it does not run; today the notch is among them and the simulator refuses it)."""
    from ...rotor.params import NOT_RUN

    return "enable_notch" not in NOT_RUN


def notch_on(v: Mapping[str, Any]) -> bool:
    """The notch is in the loop as simulated: switched on and run by the rotor kernel."""
    return bool(v.get("enable_notch", False)) and runs_notch()


def speed_dependent(v: Mapping[str, Any], rc: bool) -> bool:
    """Whether one channel's controller changes with the speed (the RC delay line, a notch that
    tracks a multiple of the speed)."""
    return rc or (notch_on(v) and float(v.get("notch_track_order", 0)) > 0)


def _channel_controller(v: Mapping[str, Any], dt: float, rc: bool, speed_hz: float):
    # the blocks the rotor kernel runs per channel: PID, C_g, RC and (once the kernel runs it)
    # the bearing's notch, in the bearing chain's order
    off = ("notch",) if not notch_on(v) else ()
    enabled = chain.enabled(v, on=("rc",) if rc else (), off=off if rc else off + ("rc",))
    k = loops.controller_sampled(v, dt, enabled, speed_hz=max(speed_hz, 10.0))
    return (np.atleast_2d(k.A), np.atleast_2d(k.B), np.atleast_2d(k.C), np.atleast_2d(k.D))


def _cross_block(v: Mapping[str, Any], dt: float, speed_hz: float):
    """Cross-feedback: input the 4 sensor displacements (m), output the 4 channel voltages."""
    kv, kd = cross_feedback.gains(v)
    w = 2.0 * math.pi * speed_hz
    alpha = pid.coefficients(v["kp"], v["ki"], v["kd"], v["kd_filter_hz"], dt)[3]
    c = (1.0 - alpha) / dt
    ks = v["sensor_gain_V_per_m"]
    # per plane p (0 = x, 1 = y): Δs_p = k_s·(s_B,p − s_A,p); states [Δs_prev, rate_prev]
    a = np.zeros((4, 4))
    b = np.zeros((4, 4))
    cm = np.zeros((4, 4))
    d = np.zeros((4, 4))
    diff = np.zeros((2, 4))
    for p in range(2):
        diff[p, p] = -ks      # channel A-p
        diff[p, 2 + p] = ks   # channel B-p
    rate_c = np.zeros((2, 4))   # rate = C·state + D·Δs
    rate_d = np.zeros((2, 2))
    for p in range(2):
        o = 2 * p
        a[o + 1, o] = -c * 1.0
        a[o + 1, o + 1] = alpha
        rate_c[p, o], rate_c[p, o + 1] = -c, alpha
        rate_d[p, p] = c
    # next Δs_prev = Δs; next rate_prev = rate
    for p in range(2):
        o = 2 * p
        b[o] = diff[p]
        b[o + 1] = c * diff[p]
    # δu_x = Ω·(k_v·rate_y + k_d·Δs_y), δu_y = −Ω·(k_v·rate_x + k_d·Δs_x); B gets +δ, A gets −δ
    du_c = np.zeros((2, 4))
    du_d = np.zeros((2, 4))
    du_c[0] = w * kv * rate_c[1]
    du_d[0] = w * (kv * rate_d[1, 1] * diff[1] + kd * diff[1])
    du_c[1] = -w * kv * rate_c[0]
    du_d[1] = -w * (kv * rate_d[0, 0] * diff[0] + kd * diff[0])
    for ch, (j, axis) in enumerate(model.CHANNELS):
        sign = 1.0 if j == 1 else -1.0
        cm[ch] = sign * du_c[axis]
        d[ch] = sign * du_d[axis]
    return a, b, cm, d


def channel_controller(v: Mapping[str, Any], rc: bool, speed_hz: float):
    """(A, B, C, D) of one channel's sampled controller; without the repetitive part (and a
    tracking notch, :func:`speed_dependent`) it does not depend on the speed, so callers sweeping
    the speed build it once."""
    return _channel_controller(v, 1.0 / v["sample_rate_hz"], rc, speed_hz)


def build(v: Mapping[str, Any], speed_hz: float | None = None, rc: bool | None = None,
          cross: bool | None = None, controller=None) -> RotorLoop:
    """Closed loop at ``speed_hz`` (default the set speed) with the blocks as switched
    (``controller``: a prebuilt :func:`channel_controller` for these values)."""
    speed_hz = float(v["speed_hz"] if speed_hz is None else speed_hz)
    rc = bool(v["enable_rc"]) if rc is None else rc
    cross = bool(v["enable_cross"]) if cross is None else cross
    dt = 1.0 / v["sample_rate_hz"]
    ad, bd = model.discretize(v, dt, speed_hz)
    kw = v["amp_gain_A_per_V"]
    smap = model.sensor_map(v)
    ts = smap @ model.plane_matrix(model.sensor_planes(v))
    cy_s = np.hstack([ts, np.zeros((4, 8))])                 # sensor-plane displacement (mapped, as the kernel)
    cy_i = np.hstack([np.zeros((4, 8)), np.eye(4)])          # currents
    ka, kb, kc, kd = _channel_controller(v, dt, rc, speed_hz) if controller is None else controller
    nk = ka.shape[0]
    # controller over the plant outputs [s (4), i (4)] → u (4)
    Ac = np.kron(np.eye(4), ka)
    Bc = np.zeros((4 * nk, 8))
    Cc = np.kron(np.eye(4), kc)
    Dc = np.zeros((4, 8))
    for ch in range(4):
        Bc[ch * nk:(ch + 1) * nk, ch] = kb[:, 0]
        Bc[ch * nk:(ch + 1) * nk, 4 + ch] = kb[:, 1]
        Dc[ch, ch] = kd[0, 0]
        Dc[ch, 4 + ch] = kd[0, 1]
    if cross:
        xa, xb, xc, xd = _cross_block(v, dt, speed_hz)
        n0 = Ac.shape[0]
        Ac = np.block([[Ac, np.zeros((n0, 4))], [np.zeros((4, n0)), xa]])
        Bc = np.vstack([Bc, np.hstack([xb, np.zeros((4, 4))])])
        Cc = np.hstack([Cc, xc])
        Dc = Dc + np.hstack([xd, np.zeros((4, 4))])
    cy = np.vstack([cy_s, cy_i])
    bu = bd[:, :4] * kw
    bf = bd[:, 4:]
    nc = Ac.shape[0]
    if int(v["compute_delay_samples"]):
        # icmd = k_w·u[k−1]: 4 more states holding u
        a = np.block([
            [ad, bu, np.zeros((12, nc))],
            [Dc @ cy, np.zeros((4, 4)), Cc],
            [Bc @ cy, np.zeros((nc, 4)), Ac],
        ])
        ext = 4
    else:
        a = np.block([[ad + bu @ Dc @ cy, bu @ Cc], [Bc @ cy, Ac]])
        ext = 0
    n = a.shape[0]
    b_force = np.zeros((n, 4))
    b_force[:12] = bf
    # runout r enters every place the sensor displacement does: s → s + r
    b_run = np.zeros((n, 4))
    dcy = np.vstack([smap, np.zeros((4, 4))])                # r in the [s, i] output vector (mapped with s)
    if ext:
        b_run[12:16] = Dc @ dcy
        b_run[16:] = Bc @ dcy
    else:
        b_run[:12] = bu @ Dc @ dcy
        b_run[12:] = Bc @ dcy
    # the RC output (and the cross-feedback) is added to u before the computation delay
    b_u = np.zeros((n, 4))
    if ext:
        b_u[12:16] = np.eye(4)
    else:
        b_u[:12] = bu
    return RotorLoop(a, b_force, b_run, b_u, 12, dt, speed_hz)
