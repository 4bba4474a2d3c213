"""The Xu 2017 bearing as a :class:`~maglev_core.simulator.Simulator`.

Turns parameter values into the kernel's coefficient vector (ZOH plant, PID, C_g, repetitive
control), holds the state, and returns traces with the power model applied. Changing the
speed retunes the repetitive delay (eq. 14, fractional) before the next sample; changing the
sample rate rebuilds every coefficient and the delay line, keeping the rotor's state.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ..simulator import Channel, Traces
from ..simulator import Simulator as SimulatorBase
from . import kernel as K
from . import pid, plant, power, repetitive
from .params import SPACE

#: controller states are clamped to this many times the voltage that saturates the amplifier
U_MAX_FACTOR = 10.0
#: numerical-stability caps of the held contact force: k·h²/m and c·h/m
CONTACT_KH2_M = 0.25
CONTACT_CH_M = 0.5


def coefficients(v: Mapping[str, Any]) -> np.ndarray:
    """Kernel coefficient vector for parameter values ``v`` (see kernel.py for the layout)."""
    dt = 1.0 / v["sample_rate_hz"]
    co = K.new_coefficients()
    ad, bd = plant.discretize(v, dt)
    co[K.AD:K.AD + 9] = ad.ravel()
    co[K.BD:K.BD + 6] = bd.ravel()
    co[K.KS] = v["sensor_gain_V_per_m"]
    co[K.KW] = v["amp_gain_A_per_V"]
    co[K.ILIM] = v["current_limit_A"]
    co[K.FGRAV] = plant.gravity_force_N(v)
    co[K.DT] = dt
    co[K.KP], co[K.KI_DT], co[K.KD_DT], co[K.ALPHA] = pid.coefficients(
        v["kp"], v["ki"], v["kd"], v["kd_filter_hz"], dt)
    co[K.KG_DT] = v["kg"] * dt
    co[K.KRC] = v["krc"]
    co[K.FL_A], co[K.FL_B] = repetitive.lowpass_coefficients(v["omega_L_rad_s"], dt)
    co[K.CF_B0], co[K.CF_B1], co[K.CF_A1] = repetitive.lead_coefficients(
        v["amp_bandwidth_rad_s"], v["kop"], dt)
    co[K.NDELAY] = repetitive.delay_samples(v["speed_hz"], v["omega_L_rad_s"], dt)
    w = 2.0 * math.pi * v["speed_hz"]
    co[K.DTHETA] = w * dt
    f_unb = v["mass_kg"] * v["unbalance_um"] * 1e-6 * w * w
    chi = math.radians(v["unbalance_phase_deg"]) + 0.5 * w * dt
    co[K.F_UNB_C], co[K.F_UNB_S] = f_unb * math.cos(chi), f_unb * math.sin(chi)
    for h in range(3):
        amp = v[f"runout{h + 1}_um"] * 1e-6
        ph = math.radians(v[f"runout{h + 1}_phase_deg"])
        co[K.RO_C + h], co[K.RO_S + h] = amp * math.cos(ph), amp * math.sin(ph)
    co[K.CG_ON] = float(v["enable_cg"])
    co[K.RC_ON] = float(v["enable_rc"])
    co[K.T_ENABLE] = v["enable_at_s"]
    co[K.DELAY1] = float(v["compute_delay_samples"])
    co[K.U_MAX] = U_MAX_FACTOR * v["current_limit_A"] / v["amp_gain_A_per_V"]
    co[K.CLEAR] = v["clearance_um"] * 1e-6
    # the contact force is held over a sample; soften it where the sample period is too long
    # for it to stay numerically stable (k·h²/m and c·h/m well below 1)
    m = v["mass_kg"]
    co[K.KC] = min(v["contact_stiffness_N_per_m"], CONTACT_KH2_M * m / dt**2)
    co[K.CC] = min(v["contact_damping_N_s_per_m"], CONTACT_CH_M * m / dt)
    co[K.M] = v["mass_kg"]
    co[K.MU] = v["contact_friction"]
    return co


def pid_steady_state(v: Mapping[str, Any]) -> np.ndarray:
    """State at the PID-only DC equilibrium: rotor centred, coil current carrying gravity."""
    st = K.new_state()
    i_dc = plant.dc_current_A(v)
    for b in (0, K.AXIS):
        st[b + K.I] = i_dc
        st[b + K.PI] = i_dc / v["amp_gain_A_per_V"]
        st[b + K.UPREV] = i_dc / v["amp_gain_A_per_V"]
    return st


class Simulator(SimulatorBase):
    """Both radial axes of the Xu 2017 rotor, sampled at ``sample_rate_hz``.

    ``reset()`` starts at the PID-only steady state: the DC equilibrium, then ``warmup_s``
    simulated with the low-power parts off so the harmonic currents are settled; t = 0 is
    the end of that warm-up.
    """

    space = SPACE
    channels = (
        Channel("x_um", "displacement x [µm]"),
        Channel("y_um", "displacement y [µm]"),
        Channel("ix_A", "coil current x [A]"),
        Channel("iy_A", "coil current y [A]"),
        Channel("ux_V", "controller output x [V]"),
        Channel("uy_V", "controller output y [V]"),
        Channel("contact", "backup-bearing contact [0/1]"),
        Channel("power_W", "supply power [W]"),
        Channel("supply_A", "supply current [A]"),
    )

    def _reset(self) -> None:
        v = self._values
        self._co = coefficients(v)
        self._dt = 1.0 / v["sample_rate_hz"]
        self._buf = np.zeros((2, repetitive.buffer_length(self._dt)))
        self._st = pid_steady_state(v)
        n_warm = int(round(v["warmup_s"] / self._dt))
        if n_warm:
            self._st[K.T] = -n_warm * self._dt
            self._co[K.T_ENABLE] = math.inf  # low-power parts stay off during the warm-up
            K.run(n_warm, self._co, self._st, self._buf, np.empty((n_warm, len(K.COLUMNS))))
            self._co[K.T_ENABLE] = v["enable_at_s"]
        self._st[K.T] = 0.0
        self._st[K.N_TOUCH] = self._st[K.N_SAT] = 0.0
        self._touchdown = False
        self._saturated = False
        self._step_count = 0

    def _apply(self, old: Mapping[str, Any], changed: Mapping[str, Any]) -> None:
        v = self._values
        if "sample_rate_hz" in changed:
            self._rebuild_for_new_rate(old)
            return
        self._co = coefficients(v)

    def _rebuild_for_new_rate(self, old: Mapping[str, Any]) -> None:
        """New sample rate: same rotor state and time, controller memory reset."""
        keep_by_axis = [(self._st[b + K.X], self._st[b + K.V], self._st[b + K.I], self._st[b + K.PI])
                        for b in (0, K.AXIS)]
        t, theta = self._st[K.T], self._st[K.THETA]
        self._co = coefficients(self._values)
        self._dt = 1.0 / self._values["sample_rate_hz"]
        self._buf = np.zeros((2, repetitive.buffer_length(self._dt)))
        self._st = K.new_state()
        for b, (x, vel, i, integ) in zip((0, K.AXIS), keep_by_axis):
            self._st[b + K.X], self._st[b + K.V], self._st[b + K.I], self._st[b + K.PI] = x, vel, i, integ
        self._st[K.T], self._st[K.THETA] = t, theta

    def _advance(self, n_steps: int) -> Traces:
        out = np.empty((n_steps, len(K.COLUMNS)))
        K.run(n_steps, self._co, self._st, self._buf, out)
        self._step_count += n_steps
        traces = {name: out[:, j] for j, name in enumerate(K.COLUMNS)}
        traces["power_W"] = power.power_W(traces["ix_A"], traces["iy_A"], self._values)
        traces["supply_A"] = power.supply_current_A(traces["power_W"], self._values)
        self._touchdown = self._st[K.N_TOUCH] > 0
        self._saturated = self._st[K.N_SAT] > 0
        return traces

    @property
    def t_s(self) -> float:
        return float(self._st[K.T])

    @property
    def dt_s(self) -> float:
        return self._dt

    def status(self) -> dict[str, Any]:
        return {
            "touchdown": bool(self._touchdown),
            "touchdown_samples": int(self._st[K.N_TOUCH]),
            "saturated": bool(self._saturated),
            "saturated_samples": int(self._st[K.N_SAT]),
            "cg_active": bool(self._st[K.ACTIVE_CG] > 0.5),
            "rc_active": bool(self._st[K.ACTIVE_RC] > 0.5),
            "rc_delay_samples": float(self._co[K.NDELAY]),
        }
