"""Closed loops of one Xu 2017 bearing axis as python-control state spaces.

Signals (one axis, Fig. 2, 3 and 5 of Xu 2017)::

    plant      u (V) ──► [x (m), i (A)]        G_w, rotor: eq. 1-2 (bearing.plant)
    PID input  e = −k_s·x + C_g(i)             C_g = k_g/s, positive current feedback (eq. 8)
    output     u = C_t(e) + k_rc·C_f·R(−i)     C_t PID, R the repetitive internal model (Fig. 5)

Continuous loops (PID, PID + C_g) are exact state spaces; the derivative is either the
paper's ideal k_D·s (realised exactly from ẋ = C_x·A·state, since C_x·B = 0) or the
preset's first-order filtered one. The continuous repetitive loop contains e^(−T_p·s) and
is not finite-dimensional: it is handled in the frequency domain (:mod:`.frequency`).

Sampled loops are built from the very blocks the kernel runs (``bearing.plant.discretize``,
``pid.transfer_function``, ``integral_feedback.transfer_function``,
``repetitive.internal_model_ss`` and ``lead_tf``), in the kernel's order of operations:
measure x[k], i[k] → u[k] → i_cmd = k_w·u[k] (or u[k−1] with one sample of computation
delay) → ZOH step. Every block is realised once (no duplicated PID states), so the
closed-loop eigenvalues carry no spurious modes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import control
import numpy as np

from ...bearing import chain, integral_feedback, pid, plant
from ..common import split_dc_mode  # noqa: F401 - one home (python-control-free), used as loops.split_dc_mode

#: derivative variants of the continuous PID
IDEAL, FILTERED = "ideal", "filtered"


@dataclass(frozen=True)
class Model:
    """One way of modelling the loop: continuous (with an ideal or filtered derivative) or
    sampled as the kernel runs it (with 0 or 1 sample of computation delay)."""

    sampled: bool
    derivative: str = FILTERED
    delay: int = 0


#: the models in which ranges and loci are evaluated, by name
MODELS = {
    "continuous": Model(False, IDEAL),
    "continuous_filtered": Model(False, FILTERED),
    "sampled": Model(True, delay=0),
    "sampled_delay": Model(True, delay=1),
}


def model(name: str) -> Model:
    if name not in MODELS:
        raise ValueError(f"unknown model {name!r} (known: {', '.join(MODELS)})")
    return MODELS[name]


@dataclass(frozen=True)
class Loop:
    """A closed loop: its python-control system and the switchable blocks it contains."""

    sys: control.StateSpace
    enabled: frozenset
    sampled: bool
    delay: int = 0

    @property
    def rc(self) -> bool:
        return "rc" in self.enabled

    @property
    def dt(self) -> float:
        return float(self.sys.dt) if self.sampled else 0.0

    def poles(self) -> np.ndarray:
        return np.linalg.eigvals(self.sys.A)


def _stack_inputs(blocks: list[control.StateSpace], dt) -> control.StateSpace:
    """MISO system y = Σ_j block_j(u_j): block-diagonal states, side-by-side inputs."""
    mats = [(np.atleast_2d(b.A), np.atleast_2d(b.B), np.atleast_2d(b.C), np.atleast_2d(b.D)) for b in blocks]
    n = sum(a.shape[0] for a, *_ in mats)
    A = np.zeros((n, n))
    B = np.zeros((n, len(blocks)))
    C = np.zeros((1, n))
    D = np.zeros((1, len(blocks)))
    o = 0
    for j, (a, b, c, d) in enumerate(mats):
        k = a.shape[0]
        A[o:o + k, o:o + k] = a
        if k:
            B[o:o + k, j] = b[:, 0]
        C[0, o:o + k] = c[0]
        D[0, j] = d[0, 0]
        o += k
    return control.ss(A, B, C, D, dt)


def _gain(k: float, dt) -> control.StateSpace:
    return control.ss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), [[k]], dt)


def _ss(sys) -> control.StateSpace:
    return control.ss(sys)


# ---------------------------------------------------------------------------- plants
def plant_continuous(v: Mapping[str, Any], with_velocity: bool = False) -> control.StateSpace:
    """Continuous plant u (V) → [x, i] (and ẋ when ``with_velocity``), from ``plant.state_space``."""
    a, b, c, _ = plant.state_space(v)
    bu = b[:, :1] * v["amp_gain_A_per_V"]           # i_cmd = k_w·u
    cx = c[:1]
    ci = np.array([[0.0, 0.0, 1.0]])
    rows = [cx, ci]
    if with_velocity:
        assert abs((cx @ bu).item()) == 0.0            # ẋ = C_x·A·state exactly
        rows.append(cx @ a)
    cm = np.vstack(rows)
    return control.ss(a, bu, cm, np.zeros((cm.shape[0], 1)))


def plant_sampled(v: Mapping[str, Any], dt: float, delay: int = 0) -> control.StateSpace:
    """ZOH plant u[k] → [x[k], i[k]] (``bearing.plant.discretize``), with ``delay`` samples on u."""
    ad, bd = plant.discretize(v, dt)
    bu = bd[:, :1] * v["amp_gain_A_per_V"]
    cm = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    sys = control.ss(ad, bu, cm, np.zeros((2, 1)), dt)
    for _ in range(int(delay)):
        sys = sys * control.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]], dt)   # u[k-1]
    return sys


# ---------------------------------------------------------------------------- controllers
def _with(v: Mapping[str, Any], **overrides) -> Mapping[str, Any]:
    """``v`` with the overrides that are not None (gains swept by ranges, loci and sweeps)."""
    over = {k: x for k, x in overrides.items() if x is not None}
    return {**v, **over} if over else v


def fold(enabled: frozenset, leaf, dt) -> control.StateSpace:
    """The controller [x, i] → u, folded over ``chain.CONTROLLER`` in order (:func:`chain.fold`
    in python-control's algebra). ``leaf(block)`` is the block's linear system."""
    return chain.fold(enabled, lambda b: _ss(leaf(b)), lambda k: _gain(k, dt), lambda s: _stack_inputs(s, dt))


def controller_sampled(v: Mapping[str, Any], dt: float, enabled: frozenset,
                       kg: float | None = None, krc: float | None = None,
                       speed_hz: float | None = None) -> control.StateSpace:
    """Sampled controller [x, i] → u exactly as ``bearing.kernel`` runs it (linear part)."""
    vv = _with(v, kg=kg, krc=krc, speed_hz=speed_hz)
    return fold(enabled, lambda b: _ss(b.sampled_tf(vv, dt)), dt)


def _post(v: Mapping[str, Any], enabled: frozenset, k: control.StateSpace, dt) -> control.StateSpace:
    """Apply the enabled series blocks that act on u after the PID (e.g. a notch) to ``k``."""
    for b in chain.CONTROLLER:
        if b.signal == ("u", "u") and b.combine == "series" and (b.switch is None or b.name in enabled):
            k = _ss(b.sampled_tf(v, dt) if dt else b.continuous_tf(v)) * k
    return k


def controller_continuous(v: Mapping[str, Any], enabled: frozenset, derivative: str = FILTERED,
                          kg: float | None = None) -> control.StateSpace:
    """Continuous controller (no repetitive part: ``"rc"`` in ``enabled`` is ignored).
    Inputs [x, i] (filtered derivative) or [x, i, ẋ] (ideal derivative)."""
    vv = _with(v, kg=kg)
    enabled = frozenset(enabled) - {"rc"}
    if derivative == FILTERED:
        return fold(enabled, lambda b: _ss(b.continuous_tf(vv)), 0)
    if derivative != IDEAL:
        raise ValueError(f"derivative must be {IDEAL!r} or {FILTERED!r}")
    # C_t = (k_p + k_I/s) + k_D·s ; the k_D·s·e term is k_D·ė with ė = −k_s·ẋ + k_g·i
    cg = "cg" in enabled
    kg = vv["kg"]
    ks = v["sensor_gain_V_per_m"]
    pi = _ss(pid.continuous_transfer_function(v["kp"], v["ki"], 0.0))
    ei = _ss(integral_feedback.continuous_transfer_function(kg)) if cg else _gain(0.0, 0)
    e = _stack_inputs([_gain(-ks, 0), ei, _gain(0.0, 0)], 0)
    de = _stack_inputs([_gain(0.0, 0), _gain(v["kd"] * (kg if cg else 0.0), 0),
                        _gain(-v["kd"] * ks, 0)], 0)
    return _post(vv, enabled, pi * e + de, 0)


# ---------------------------------------------------------------------------- closed loops
def continuous_loop(v: Mapping[str, Any], enabled: frozenset, derivative: str = FILTERED,
                    kg: float | None = None, amp_scale: float = 1.0) -> Loop:
    """Continuous closed loop of the ``enabled`` blocks but the repetitive one (whose delay
    is not finite-dimensional); ``amp_scale`` multiplies the loop gain at u."""
    enabled = frozenset(enabled) - {"rc"}
    p = plant_continuous(v, with_velocity=(derivative == IDEAL))
    k = controller_continuous(v, enabled, derivative, kg)
    cl = control.feedback(p * amp_scale, k, sign=1)
    return Loop(cl, enabled, sampled=False)


def sampled_loop(v: Mapping[str, Any], enabled: frozenset, delay: int | None = None,
                 kg: float | None = None, krc: float | None = None, speed_hz: float | None = None,
                 dt: float | None = None, amp_scale: float = 1.0) -> Loop:
    """Sampled closed loop as the kernel runs it (``delay`` defaults to compute_delay_samples)."""
    dt = 1.0 / v["sample_rate_hz"] if dt is None else dt
    delay = int(v["compute_delay_samples"]) if delay is None else int(delay)
    p = plant_sampled(v, dt, delay)
    k = controller_sampled(v, dt, frozenset(enabled), kg, krc, speed_hz)
    cl = control.feedback(p * amp_scale, k, sign=1)
    return Loop(cl, frozenset(enabled), sampled=True, delay=delay)


# ---------------------------------------------------------------------------- pole summaries
def stability_abscissa(loop: Loop) -> float:
    """max Re(s) (continuous) or max |z| − 1 (sampled) over the loop's poles,
    the structural repetitive DC mode excluded (see :func:`split_dc_mode`)."""
    poles = loop.poles()
    if loop.rc:
        poles, _ = split_dc_mode(poles, loop.sampled)
    if loop.sampled:
        return float(np.max(np.abs(poles)) - 1.0)
    return float(np.max(poles.real))


def model_loop(v: Mapping[str, Any], name: str, enabled: frozenset, **kw) -> Loop:
    """The closed loop of the ``enabled`` blocks in model ``name`` (:data:`MODELS`); ``kw`` as
    for the loop builders. The continuous models leave the repetitive part out (see
    :mod:`.frequency`)."""
    m = model(name)
    if m.sampled:
        return sampled_loop(v, enabled, delay=m.delay, **kw)
    return continuous_loop(v, enabled, m.derivative, **kw)
