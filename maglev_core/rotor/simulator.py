"""The whole Xu 2017 rotor as a :class:`~maglev_core.simulator.Simulator`.

Parameter values → the kernel's coefficients: the 4-DOF ZOH plant at the current speed
(``model``), the bearing's per-channel blocks with the bearing's own coefficient functions
(``bearing.simulator.coefficients`` supplies the PID, C_g, repetitive and limit figures, so
they are computed in one place), cross-feedback, gimbal moment, couple unbalance, runout per
sensor. A speed change rebuilds the ZOH matrices and retunes the repetitive delay before the
next sample.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ..bearing import kernel as BK
from ..bearing import chain, repetitive
from ..bearing import simulator as bearing_simulator
from ..params import ParamError
from ..simulator import Channel, Traces
from ..simulator import Simulator as SimulatorBase
from . import cross_feedback, model
from . import kernel as K
from .params import SPACE

#: speed spacing of the ZOH grid interpolated during a run-up
GRID_DHZ = 1.0

#: kernel coefficients that mean the same in the bearing's kernel (copied from its vector)
_SHARED = ("KS", "KW", "ILIM", "FGRAV", "DT", "KP", "KI_DT", "KD_DT", "ALPHA", "KG_DT", "KRC", "FL_A",
           "FL_B", "CF_B0", "CF_B1", "CF_A1", "NDELAY", "CG_ON", "RC_ON", "T_ENABLE", "DELAY1", "U_MAX",
           "CLEAR", "MU")


def mech_rows(v: Mapping[str, Any], dt: float, speed_hz: float) -> tuple[np.ndarray, float, float]:
    """Mechanical rows of [Ad | Bd] (8 × 20, flattened) and the amplifier's (IA, IB)."""
    ad, bd = model.discretize(v, dt, speed_hz)
    rows = np.hstack([ad[:8], bd[:8]])
    return rows.ravel(), float(ad[8, 8]), float(bd[8, 0])


def speed_grid(v: Mapping[str, Any], top_hz: float) -> np.ndarray:
    """[Ad | Bd] mechanical rows at 0, GRID_DHZ, … ≥ top_hz (for the run-up)."""
    dt = 1.0 / v["sample_rate_hz"]
    n = int(math.ceil(top_hz / GRID_DHZ)) + 2
    return np.array([mech_rows(v, dt, g * GRID_DHZ)[0] for g in range(n)])


def effective_mass_kg(v: Mapping[str, Any], z: float) -> float:
    """Mass the rotor presents at axial position z: 1/m_eff = 1/m + z²/J_t."""
    return 1.0 / (1.0 / v["mass_kg"] + z * z / v["transverse_inertia_kg_m2"])


def coefficients(v: Mapping[str, Any]) -> np.ndarray:
    dt = 1.0 / v["sample_rate_hz"]
    bco = bearing_simulator.coefficients(v)
    co = K.new_coefficients()
    for name in _SHARED:
        co[getattr(K, name)] = bco[getattr(BK, name)]
    co[K.PM:K.PM + K.N_PM], co[K.IA], co[K.IB] = mech_rows(v, dt, v["speed_hz"])
    zb = model.positions(v, "bearing")
    zs = model.positions(v, "sensor")
    zc = model.positions(v, "backup")
    co[K.ZB_A], co[K.ZB_B] = zb
    co[K.ZS_A], co[K.ZS_B] = zs
    co[K.ZC_A], co[K.ZC_B] = zc
    # contact: the bearing's law per backup plane, softened for the mass the rotor presents there
    for j, z in enumerate(zc):
        meff = effective_mass_kg(v, z)
        co[K.MEFF_A + j] = meff
    meff = min(co[K.MEFF_A], co[K.MEFF_B])
    co[K.KC] = min(v["contact_stiffness_N_per_m"], chain.CONTACT_KH2_M * meff / dt**2)
    co[K.CC] = min(v["contact_damping_N_s_per_m"], chain.CONTACT_CH_M * meff / dt)
    # runout: sensor A the bearing's pattern, sensor B scaled and turned
    for j, (scale, turn) in enumerate(((1.0, 0.0), (v["runout_b_scale"], math.radians(v["runout_b_phase_deg"])))):
        base = K.RO_A + 6 * j
        for h in range(3):
            amp = scale * v[f"runout{h + 1}_um"] * 1e-6
            ph = math.radians(v[f"runout{h + 1}_phase_deg"]) + turn
            co[base + h], co[base + 3 + h] = amp * math.cos(ph), amp * math.sin(ph)
    jp, jt = v["polar_inertia_kg_m2"], v["transverse_inertia_kg_m2"]
    co[K.UNB_ME] = v["mass_kg"] * v["unbalance_um"] * 1e-6
    co[K.UNB_PH] = math.radians(v["unbalance_phase_deg"])
    co[K.CPL] = (jt - jp) * v["couple_unbalance_urad"] * 1e-6
    co[K.CPL_PH] = math.radians(v["couple_unbalance_phase_deg"])
    co[K.GIMBAL_M] = model.gimbal_moment_Nm(v)
    co[K.GIMBAL_PER_W] = jp * math.radians(v["gimbal_rate_deg_s"])
    co[K.CROSS_ON] = float(v["enable_cross"])
    co[K.CROSS_KV], co[K.CROSS_KD] = cross_feedback.gains(v)
    co[K.SPEED] = v["speed_hz"]
    co[K.RAMP_START] = v["runup_start_hz"]
    co[K.RAMP_TOP] = v["runup_top_hz"]
    co[K.RAMP_RATE] = v["runup_rate_hz_s"]
    co[K.GRID_DHZ] = GRID_DHZ
    co[K.BAND_LO], co[K.BAND_HI] = 0.0, math.inf
    co[K.FADE_STEP] = 1.0 if v["rc_fade_s"] <= 0 else min(1.0, dt / v["rc_fade_s"])
    return co


def steady_state(v: Mapping[str, Any]) -> np.ndarray:
    """PID-only DC equilibrium: rotor centred, each channel's current carrying its gravity share."""
    st = K.new_state()
    i_dc = model.dc_currents_A(v)
    for c in range(4):
        st[K.ICUR + c] = i_dc[c]
        b = K.CH0 + c * K.CH
        st[b + K.PI] = i_dc[c] / v["amp_gain_A_per_V"]
        st[b + K.UPREV] = i_dc[c] / v["amp_gain_A_per_V"]
    st[K.RC_GAIN] = 0.0
    return st


def channel_power_W(currents: list[np.ndarray], v: Mapping[str, Any]) -> np.ndarray:
    """The bearing's power model (``bearing.power``) over the four real channel currents:
    P = base_power_W + R·Σ_c i_c²."""
    return v["base_power_W"] + v["coil_resistance_ohm"] * sum(np.square(i) for i in currents)


class Simulator(SimulatorBase):
    """The rotor in bearings A and B, four channels, sampled at ``sample_rate_hz``.

    ``reset()`` starts as the bearing's simulator does: DC equilibrium, then ``warmup_s`` with
    the low-power parts off; t = 0 is the end of the warm-up. ``ramp=True`` runs the run-up
    speed profile from t = enable_at_s (``band_hz`` = the repetitive controller's stable band).
    """

    space = SPACE
    channels = tuple(
        [Channel(f"{a}_{p}_um", f"displacement {a} at bearing {p.upper()} [µm]") for p in "ab" for a in "xy"]
        + [Channel(f"i_{p}{a}_A", f"coil current {p.upper()}-{a} [A]") for p in "ab" for a in "xy"]
        + [Channel(f"u_{p}{a}_V", f"controller output {p.upper()}-{a} [V]") for p in "ab" for a in "xy"]
        + [Channel("contact", "backup-bearing contact [0/1]"), Channel("speed_hz", "rotor speed [Hz]"),
           Channel("rc_gain", "repetitive output gain (fade) [0..1]"),
           Channel("power_W", "supply power [W]"), Channel("supply_A", "supply current [A]")])

    def __init__(self, values: Mapping[str, Any], ramp: bool = False,
                 band_hz: tuple[float, float] = (0.0, math.inf)):
        if values.get("enable_notch"):   # inherited from the bearing's Params; the rotor kernel has no notch
            raise ParamError("enable_notch: the whole-rotor model does not run the notch filter yet "
                             "(use the xu2017 bearing presets for it)")
        self._ramp = ramp
        self._band = band_hz
        super().__init__(values)

    def _grid(self) -> np.ndarray:
        v = self._values
        if self._ramp:
            return speed_grid(v, max(v["runup_top_hz"], v["runup_start_hz"]))
        return np.zeros((2, K.N_PM))

    def _coefficients(self) -> np.ndarray:
        co = coefficients(self._values)
        co[K.RAMP_ON] = 1.0 if self._ramp else 0.0
        co[K.BAND_LO], co[K.BAND_HI] = self._band
        return co

    def _reset(self) -> None:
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
        out = np.empty((n_steps, len(K.COLUMNS)))
        K.run(n_steps, self._co, self._st, self._buf, self._grid_rows, out)
        self._step_count += n_steps
        traces = {name: out[:, j] for j, name in enumerate(K.COLUMNS)}
        traces["power_W"] = channel_power_W([traces[f"i_{c}_A"] for c in ("ax", "ay", "bx", "by")], self._values)
        traces["supply_A"] = traces["power_W"] / self._values["bus_voltage_V"]
        return traces

    @property
    def t_s(self) -> float:
        return float(self._st[K.T])

    @property
    def dt_s(self) -> float:
        return self._dt

    def status(self) -> dict[str, Any]:
        return {
            "touchdown": bool(self._st[K.N_TOUCH] > 0),
            "touchdown_samples": int(self._st[K.N_TOUCH]),
            "saturated": bool(self._st[K.N_SAT] > 0),
            "saturated_samples": int(self._st[K.N_SAT]),
            "cg_active": bool(self._st[K.ACTIVE_CG] > 0.5),
            "rc_active": bool(self._st[K.ACTIVE_RC] > 0.5),
            "rc_delay_samples": float(self._st[K.NDELAY_NOW] if self._ramp else self._co[K.NDELAY]),
            "speed_hz": float(self._st[K.SPEED_NOW]),
        }
