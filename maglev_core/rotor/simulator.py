"""The whole Xu 2017 rotor as a :class:`~maglev_core.simulator.Simulator`.

Parameter values → the kernel's coefficients by the declared chain (``chain.py``): the
4-DOF ZOH plant at the current speed (``model``), the bearing's per-channel blocks with the
bearing's own declarations and coefficient functions (PID, C_g, RC, notch, delay, amplifier,
supervisor), cross-feedback, gimbal moment, couple unbalance, runout per sensor. A speed
change rebuilds the ZOH matrices, retunes the repetitive delay and a speed-tracking notch
before the next sample.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ..bearing import power, repetitive
from ..bearing.simulator import BlockStatus
from ..simulator import Channel, Traces
from ..simulator import Simulator as SimulatorBase
from . import chain, model
from . import kernel as K
from .chain import GRID_DHZ, effective_mass_kg, mech_rows  # noqa: F401  (public names of this module)
from .params import SPACE


def speed_grid(v: Mapping[str, Any], top_hz: float) -> np.ndarray:
    """[Ad | Bd] mechanical rows at 0, GRID_DHZ, … ≥ top_hz (for the run-up)."""
    dt = 1.0 / v["sample_rate_hz"]
    n = int(math.ceil(top_hz / GRID_DHZ)) + 2
    return np.array([mech_rows(v, dt, g * GRID_DHZ)[0] for g in range(n)])


def coefficients(v: Mapping[str, Any]) -> np.ndarray:
    """Kernel coefficient vector for parameter values ``v`` (every block's, see chain.py)."""
    return chain.coefficients(v)


def steady_state(v: Mapping[str, Any]) -> np.ndarray:
    """PID-only DC equilibrium: rotor centred, each channel's current carrying its gravity share."""
    st = K.new_state()
    i_dc = model.dc_currents_A(v)
    for c in range(4):
        b = c * K.CH
        st[b + K.I] = i_dc[c]
        st[b + K.PI] = i_dc[c] / v["amp_gain_A_per_V"]
        st[b + K.UPREV] = i_dc[c] / v["amp_gain_A_per_V"]
    st[K.RC_GAIN] = 0.0
    return st


#: the kernel's ``out`` columns of the four channel currents, in the power model's order
I_COLS = tuple(K.COLUMNS.index(f"i_{c}_A") for c in ("ax", "ay", "bx", "by"))


class Simulator(BlockStatus, SimulatorBase):
    """The rotor in bearings A and B, four channels, sampled at ``sample_rate_hz``.

    ``reset()`` starts as the bearing's simulator does: DC equilibrium, then ``warmup_s`` with
    the low-power parts off; t = 0 is the end of the warm-up. ``ramp=True`` runs the run-up
    speed profile from t = enable_at_s (``band_hz`` = the repetitive controller's stable band).
    ``cg_held_off``: likewise for C_g (``cg_guard.held_off``; RC is then off too).
    ``rc_held_off``: a reason (``rc_guard.held_off``, the steady scenario's decision at its speed)
    to hold the repetitive controller off whatever ``enable_rc`` says; ``status()`` carries it.
    A change of the values does not decide again (the decision needs the linear analysis, which
    a real-time thread must not run): a live caller decides elsewhere and passes the result to
    :meth:`hold_rc`.
    """

    space = SPACE
    _K = K
    channels = tuple(
        [Channel(f"{a}_{p}_um", f"displacement {a} at bearing {p.upper()} [µm]") for p in "ab" for a in "xy"]
        + [Channel(f"i_{p}{a}_A", f"coil current {p.upper()}-{a} [A]") for p in "ab" for a in "xy"]
        + [Channel(f"u_{p}{a}_V", f"controller output {p.upper()}-{a} [V]") for p in "ab" for a in "xy"]
        + [Channel("contact", "backup-bearing contact [0/1]"), Channel("speed_hz", "rotor speed [Hz]"),
           Channel("rc_gain", "repetitive output gain (fade) [0..1]"),
           Channel("power_W", "supply power [W]"), Channel("supply_A", "supply current [A]")])

    def __init__(self, values: Mapping[str, Any], ramp: bool = False,
                 band_hz: tuple[float, float] = (0.0, math.inf), rc_held_off: str | None = None,
                 cg_held_off: str | None = None):
        self._ramp = ramp
        self._cg_held_off = cg_held_off
        self._band = band_hz
        self._rc_held_off = rc_held_off
        self._hold_request: tuple[str | None] | None = None
        super().__init__(values)

    def hold_rc(self, reason: str | None) -> None:
        """Queue a new hold (``reason``, or None to run RC as switched) for the next step, as
        :meth:`set` queues a value (thread-safe). Held off, the supervisor ramps RC out and clears
        it; released, it ramps it in."""
        with self._lock:
            self._hold_request = (reason,)

    def _grid(self) -> np.ndarray:
        v = self._values
        if self._ramp:
            return speed_grid(v, max(v["runup_top_hz"], v["runup_start_hz"]))
        return np.zeros((2, K.N_PM))

    def _coefficients(self) -> np.ndarray:
        co = coefficients(self._values)
        co[K.RAMP_ON] = 1.0 if self._ramp else 0.0
        co[K.BAND_LO], co[K.BAND_HI] = self._band
        if self._cg_held_off:
            co[K.CG_ON] = 0.0      # likewise C_g (cg_guard.held_off); RC then runs nowhere (it needs C_g)
            co[K.RC_ON] = 0.0
        if self._rc_held_off:
            co[K.RC_ON] = 0.0      # the supervisor then never wants RC: it stays off and its state clear
        return co

    def _reset(self) -> None:
        K.ready()
        v = self._values
        self._co = self._coefficients()
        self._grid_rows = self._grid()
        self._dt = 1.0 / v["sample_rate_hz"]
        self._buf = np.zeros((4, repetitive.buffer_length(self._dt)))
        self._st = steady_state(v)
        n_warm = int(round(v["warmup_s"] / self._dt))
        if n_warm:
            self._st[K.T] = -n_warm * self._dt
            ramp_on = self._co[K.RAMP_ON]
            self._co[K.T_ENABLE] = math.inf
            self._co[K.RAMP_ON] = 0.0
            if self._ramp:   # warm up at the start speed
                self._co[K.PM:K.PM + K.N_PM] = mech_rows(v, self._dt, v["runup_start_hz"])[0]
                self._co[K.SPEED] = v["runup_start_hz"]
            K.run(n_warm, self._co, self._st, self._buf, self._grid_rows, np.empty((n_warm, len(K.COLUMNS))))
            self._co = self._coefficients()
            self._co[K.RAMP_ON] = ramp_on
        self._st[K.T] = 0.0
        self._st[K.N_TOUCH] = self._st[K.N_SAT] = 0.0
        self._step_count = 0

    def _apply(self, old: Mapping[str, Any], changed: Mapping[str, Any]) -> None:
        if "sample_rate_hz" in changed:
            self._reset()
            return
        self._co = self._coefficients()

    def _advance(self, n_steps: int) -> Traces:
        with self._lock:
            request, self._hold_request = self._hold_request, None
        if request is not None and request[0] != self._rc_held_off:
            self._rc_held_off = request[0]
            self._co = self._coefficients()
        out = np.empty((n_steps, len(K.COLUMNS)))
        K.run(n_steps, self._co, self._st, self._buf, self._grid_rows, out)
        self._step_count += n_steps
        traces = {name: out[:, j] for j, name in enumerate(K.COLUMNS)}
        traces["power_W"], traces["supply_A"] = power.channel_power_W(out, I_COLS, self._values)
        return traces

    def status(self) -> dict[str, Any]:
        return {**self.block_status(),
                "rc_delay_samples": float(self._st[K.NDELAY_NOW] if self._ramp else self._co[K.NDELAY]),
                "rc_held_off": self._rc_held_off,
                "cg_held_off": self._cg_held_off,
                "speed_hz": float(self._st[K.SPEED_NOW])}
