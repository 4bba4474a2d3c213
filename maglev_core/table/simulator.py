"""Simulator of the Hu 2009 maglev table: parameter values -> kernel coefficients -> traces.

``coefficients`` turns a values dict into the kernel's flat coefficient array, block by block
as chain.py declares them. ``TableSimulator`` holds the state, starts it at the static
equilibrium of the initial set-point (eq. 1 solved for the currents; integrators preloaded),
settles it for ``warmup_s``, and then advances in chunks. Actions: ``step`` toggles the
set-point between −step_mm and the nominal gap (the lift-off of Fig. 4); ``push`` starts the
downward force pulse.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..simulator import Channel, Traces
from ..simulator import Simulator as SimulatorBase
from . import chain
from . import kernel as K
from . import power
from .decoupling import IN
from .force_law import linear_stiffness, pair_constant, pair_force
from .fuzzy_pid import RULES
from .geometry import kinematics
from .params import SPACE

CHANNELS = (
    Channel("t_s", "time [s]"),
    Channel("z_um", "heave z [µm]"),
    Channel("roll_mrad", "roll α [mrad]"),
    Channel("pitch_mrad", "pitch β [mrad]"),
    *(Channel(f"gap{k}_mm", f"upper air gap, pair {k} [mm]") for k in range(1, 5)),
    *(Channel(f"i{k}_A", f"control current i, pair {k} [A]") for k in range(1, 5)),
    Channel("power_W", "coil copper loss [W]"),
    Channel("ref_um", "heave set-point [µm]"),
    Channel("kp_eff_V_per_V", "effective K_p of loop 1 [V/V]"),
    Channel("flags", "bit 0 touching, bit 1 current-limited, bit 2 diverged"),
)
#: the channels the kernel writes (power_W is computed from the currents afterwards, power.py)
KERNEL_CHANNELS = tuple(c for c in CHANNELS if c.name != "power_W")
_COLUMNS = (K.OUT_T, K.OUT_Z, K.OUT_ROLL, K.OUT_PITCH, *range(K.OUT_GAP, K.OUT_GAP + 4),
            *range(K.OUT_I, K.OUT_I + 4), K.OUT_REF, K.OUT_KP, K.OUT_FLAGS)


def lumped_stiffness(v: Mapping[str, Any]) -> tuple[float, float]:
    """Whole-table k_i (N/A) and k_x (N/m) at the nominal gap: four identical pairs (section 4)."""
    k_i, k_x = linear_stiffness(pair_constant(v["pole_area_cm2"], v["turns"]),
                                v["bias_upper_A"], v["bias_lower_A"], v["gap_mm"] * 1e-3)
    return 4.0 * k_i, 4.0 * k_x


def coefficients(v: Mapping[str, Any]) -> np.ndarray:
    """Kernel coefficient vector (every block's, see chain.py)."""
    return chain.coefficients(v)


def equilibrium_drive(v: Mapping[str, Any], coef: np.ndarray, z_ref: float) -> np.ndarray:
    """Loop outputs (u_z, u_α, u_β) in V that hold the table level at heave ``z_ref`` (eq. 1, statics).

    Newton's method on Jᵀ·F(i, z) + Q_g = 0 with i = k_a·(eq. 19–22)·u; the result is clipped to
    the current limit (then the table cannot be held and will touch down, as it should).
    """
    J = kinematics(v["a_mm"] * 1e-3, v["b_mm"] * 1e-3)
    zc = J @ np.array([z_ref, 0.0, 0.0])
    kq = coef[K.C_KQ:K.C_KQ + 4]
    qg = coef[K.C_QG:K.C_QG + 3]
    kamp, ilim = coef[K.C_KAMP], coef[K.C_ILIM]

    def residual(u):
        i = np.clip(kamp * (IN @ u), -ilim, ilim)
        f = np.array([pair_force.py_func(kq[k], coef[K.C_BU], coef[K.C_BL], i[k], zc[k],
                                         coef[K.C_GAP], coef[K.C_GMIN]) for k in range(4)])
        return J.T @ f + qg

    u = np.zeros(3)
    for _ in range(50):
        r = residual(u)
        jac = np.column_stack([(residual(u + 1e-6 * e) - r) / 1e-6 for e in np.eye(3)])
        try:
            du = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            break
        u = u + du
        if np.max(np.abs(du)) < 1e-12:
            break
    limit = ilim / kamp
    return np.clip(u, -limit, limit) if np.all(np.isfinite(u)) else np.zeros(3)


class Simulator(SimulatorBase):
    """Sampled simulation of the table (see module docstring and kernel.py)."""

    space = SPACE
    channels = CHANNELS
    actions = ("step", "push")

    @property
    def t_s(self) -> float:
        return float(self._st[K.S_T])

    @property
    def dt_s(self) -> float:
        return float(self._co[K.C_DT])

    def status(self) -> dict[str, Any]:
        s = self._st
        return {
            "touchdown": bool(s[K.S_TOUCH] > 0.5),
            "saturated": bool(s[K.S_SAT] > 0.5),
            "diverged": bool(s[K.S_DIVERGED] > 0.5),
            "touchdown_samples": int(s[K.S_TOUCH_SAMPLES]),
            "lifted": bool(self._st[K.S_REF] == 0.0),
        }

    def _reset(self) -> None:
        K.ready()
        v = self._values
        self._co = coefficients(v)
        self._st = s = np.zeros(K.N_STATE)
        z0 = -v["step_mm"] * 1e-3
        self._seed(z0)
        n_warm = int(round(v["warmup_s"] * v["sample_rate_hz"]))
        if n_warm:
            self._run(n_warm)
        s[K.S_T] = 0.0
        s[K.S_TOUCH] = s[K.S_SAT] = s[K.S_TOUCH_SAMPLES] = 0.0

    def _seed(self, z_ref: float) -> None:
        """Put the table at rest, level, at ``z_ref``, with currents and integrators in equilibrium."""
        v, c, s = self._values, self._co, self._st
        s[K.S_REF] = z_ref
        s[K.S_Q:K.S_Q + 3] = (z_ref, 0.0, 0.0)
        u = equilibrium_drive(v, c, z_ref)
        uk = IN @ u
        s[K.S_I:K.S_I + 4] = np.clip(c[K.C_KAMP] * uk, -c[K.C_ILIM], c[K.C_ILIM])
        ks, wp, wd = c[K.C_KS], c[K.C_WP], c[K.C_WD]
        if v["decoupling"]:                        # loops z, b·α, a·β (+ an unused 4th slot)
            r = y = np.array([ks * z_ref, 0.0, 0.0, 0.0])
            kp = np.array([v["kp_z"], v["kp_roll"], v["kp_pitch"], 0.0])
            loops = np.append(u, 0.0)
        else:                                      # one loop per corner, heave gains
            r = y = np.full(4, ks * z_ref)
            kp = np.full(4, v["kp_z"])
            loops = uk
        s[K.S_INT:K.S_INT + 4] = loops - kp * (wp * r - y)
        s[K.S_XD:K.S_XD + 4] = wd * r - y
        s[K.S_EP:K.S_EP + 4] = r - y

    def _apply(self, old: Mapping[str, Any], changed: Mapping[str, Any]) -> None:
        self._co = coefficients(self._values)

    def step_target_m(self, ref_m: float) -> float:
        """Where ``step`` moves the heave set-point from ``ref_m``: to the nominal gap (0) from
        the lowered set-point, else back down to −step_mm."""
        return 0.0 if ref_m != 0.0 else -self._values["step_mm"] * 1e-3

    def _do_action(self, action: str) -> None:
        s = self._st
        if action == "step":
            s[K.S_REF] = self.step_target_m(s[K.S_REF])
        elif action == "push":
            s[K.S_PUSH_LEFT] = self._values["push_duration_s"]

    def _run(self, n: int) -> np.ndarray:
        out = np.empty((n, K.N_OUT))
        K.run(n, self._co, self._st, RULES, out)
        return out

    def _advance(self, n_steps: int) -> Traces:
        out = self._run(max(0, n_steps))
        traces = {ch.name: out[:, col].copy() for ch, col in zip(KERNEL_CHANNELS, _COLUMNS)}
        traces["power_W"] = power.power_W([traces[f"i{k}_A"] for k in range(1, 5)], self._values)
        return {ch.name: traces[ch.name] for ch in CHANNELS}
