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
from . import chain
from . import kernel as K
from . import plant, power, repetitive
from .params import SPACE

def coefficients(v: Mapping[str, Any]) -> np.ndarray:
    """Kernel coefficient vector for parameter values ``v`` (every block's, see chain.py)."""
    return chain.coefficients(v)


def pid_steady_state(v: Mapping[str, Any]) -> np.ndarray:
    """State at the PID-only DC equilibrium: rotor centred, coil current carrying gravity."""
    st = K.new_state()
    i_dc = plant.dc_current_A(v)
    for b in (0, K.AXIS):
        st[b + K.I] = i_dc
        st[b + K.PI] = i_dc / v["amp_gain_A_per_V"]
        st[b + K.UPREV] = i_dc / v["amp_gain_A_per_V"]
    return st


class BlockStatus:
    """``t_s``, ``dt_s`` and the status of the bearing's blocks for a simulator whose kernel
    module ``_K`` runs them with their index names (this one and the whole rotor's): contact and
    clipping counts, C_g/RC/notch active, the supervisor's state machine and weights."""

    _K: Any

    @property
    def t_s(self) -> float:
        return float(self._st[self._K.T])

    @property
    def dt_s(self) -> float:
        return self._dt

    def block_status(self) -> dict[str, Any]:
        k, st = self._K, self._st
        return {
            "touchdown": bool(st[k.N_TOUCH] > 0),
            "touchdown_samples": int(st[k.N_TOUCH]),
            "saturated": bool(st[k.N_SAT] > 0),
            "saturated_samples": int(st[k.N_SAT]),
            "cg_active": bool(st[k.ACTIVE_CG] > 0.5),
            "rc_active": bool(st[k.ACTIVE_RC] > 0.5),
            "notch_active": bool(st[k.ACTIVE_NOTCH] > 0.5),
            "levitating": bool(st[k.MODE] == k.LEVITATING),
            "liftoff_logic": bool(self._co[k.LIFTOFF] > 0.5),
            "cg_weight": float(st[k.W_CG]),
            "rc_weight": float(st[k.W_RC]),
        }


class Simulator(BlockStatus, SimulatorBase):
    """Both radial axes of the Xu 2017 rotor, sampled at ``sample_rate_hz``.

    ``reset()`` starts at the PID-only steady state: the DC equilibrium, then ``warmup_s``
    simulated with the low-power parts off so the harmonic currents are settled; t = 0 is
    the end of that warm-up.
    """

    space = SPACE
    _K = K
    channels = (
        Channel("t_s", "time [s]"),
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
        K.ready()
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
        return traces

    def status(self) -> dict[str, Any]:
        return {**self.block_status(), "rc_delay_samples": float(self._co[K.NDELAY])}
