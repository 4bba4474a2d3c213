"""Campbell diagram of the rotor's sampled closed loop: every rotor mode vs speed, blocks as switched.

For each speed the closed loop without the repetitive controller (``closed_loop.build``, PID,
C_g, cross-feedback and — once the rotor kernel runs it — the notch as switched) is formed and
its eigenvalues z mapped to s = ln(z)/h. The rotor modes are the oscillatory eigenvalues
(Im s > 0) whose eigenvector moves the rotor: its positions (µm) carry at least
:data:`ROTOR_SHARE` of the norm of (positions, currents), currents counted as the current that
makes the force of 1 µm of magnet stiffness. Each is labelled by its shape, cylindrical
(centre-of-mass motion) or conical (tilt, as the displacement l·φ at the bearings), and by its
whirl: decomposing the planar motion x + i·y of the mode into e^{+jωt} and e^{−jωt} parts,
forward when the +jωt part (the spin's direction) is larger. Two oscillatory eigenvalues that
coincide (within :data:`DEGENERATE_REL`; the cylindrical pair of a symmetric rotor has no
gyroscopic split) span one eigenspace in which any combination is an eigenvector, so the label
of LAPACK's basis would be arbitrary: the pair is first rotated into its circular basis (one
vector purely forward, x + i·y, one purely backward, x − i·y; :func:`circular_basis`) and
each of its two modes labelled from that.

With the repetitive controller (RC) switched on, the stability of each speed is that of the
whole loop *with* RC: its internal model adds a pole pair beside every harmonic of Ω (the delay
line, ≈ 436 states at 200 Hz), so the count of poles outside the unit circle comes from the
argument principle on det χ (:mod:`.repetitive_loop`, exact, tens of ms per speed), and an
RC-loop pole outside the circle is located and drawn as a mode of its own (``"source": "rc"``,
labelled from its shape like the others). The other modes stay those of the loop without RC
(RC moves them little away from the harmonics). RC without C_g integrates the gravity current
(the DC ramps), which the diagram reports as unstable at every speed, like the bearing's verdict.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from ...rotor import model
from . import closed_loop, repetitive_loop

#: default speed grid: 31 speeds over 0 … 400 Hz
SPEEDS_HZ = np.linspace(0.0, 400.0, 31)
#: a mode is a rotor mode when its positions carry at least this share of the (position, current)
#: norm; what is left out are the controller's and amplifier's own modes (share ≈ 0)
ROTOR_SHARE = 0.03


#: two oscillatory eigenvalues s closer than this, relative to |s|, are one degenerate pair (the
#: symmetric rotor's cylindrical pair is split by ~1e-10 of round-off; the smallest physical
#: split, the conical pair's J_p·Ω/J_t at the grid's lowest non-zero speed, is ~1e-1)
DEGENERATE_REL = 1e-6


def _planar(v: Mapping[str, Any], vec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(cylindrical (x, y), conical (l·φx, l·φy)): a mode's two planar motions, in metres at the
    bearings (l: half the bearing span)."""
    za, zb = model.positions(v, "bearing")
    half = 0.5 * (zb - za)
    return np.array([vec[0], vec[1]]), half * np.array([vec[2], vec[3]])


def _shape(cyl: np.ndarray, con: np.ndarray) -> str:
    return "cylindrical" if np.linalg.norm(cyl) >= np.linalg.norm(con) else "conical"


def circular_basis(v: Mapping[str, Any], vec1: np.ndarray, vec2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The eigenspace spanned by ``vec1``, ``vec2`` (one degenerate pair) in its circular basis:
    (forward vector, backward vector), unit norm. With f_k = a_k + i·b_k and g_k = a_k − i·b_k
    the forward / backward amplitudes of ``vec_k``'s planar motion (the pair's dominant shape),
    g₂·vec1 − g₁·vec2 has no backward part and f₂·vec1 − f₁·vec2 no forward part; the result
    does not depend on which basis of the eigenspace the eigen-solver returned."""
    (cyl1, con1), (cyl2, con2) = _planar(v, vec1), _planar(v, vec2)
    shape = _shape(np.hypot(np.abs(cyl1), np.abs(cyl2)), np.hypot(np.abs(con1), np.abs(con2)))   # the pair's
    (a1, b1), (a2, b2) = (cyl1, cyl2) if shape == "cylindrical" else (con1, con2)
    f1, g1, f2, g2 = a1 + 1j * b1, a1 - 1j * b1, a2 + 1j * b2, a2 - 1j * b2
    fwd = g2 * vec1 - g1 * vec2
    bwd = f2 * vec1 - f1 * vec2
    return fwd / max(np.linalg.norm(fwd), 1e-300), bwd / max(np.linalg.norm(bwd), 1e-300)


def _classify(v: Mapping[str, Any], vec: np.ndarray) -> tuple[str, str, float]:
    cyl, con = _planar(v, vec)
    shape = _shape(cyl, con)
    a, b = cyl if shape == "cylindrical" else con
    fwd = abs(a + 1j * b)
    bwd = abs(a - 1j * b)
    whirl = "forward" if fwd >= bwd else "backward"
    pos = math.sqrt(float(np.sum(np.abs(cyl) ** 2 + np.abs(con) ** 2)))
    cur_scale = v["position_stiffness_N_per_m"] * 1e-6 / v["current_stiffness_N_per_A"] / 1e-6
    cur = float(np.linalg.norm(vec[8:12])) / max(cur_scale, 1e-30)
    share = pos / math.hypot(pos, cur) if pos > 0 else 0.0
    return shape, whirl, share


def _mode(v: Mapping[str, Any], zk: complex, vec: np.ndarray, dt: float, source: str) -> dict | None:
    s = complex(np.log(complex(zk))) / dt
    shape, whirl, share = _classify(v, vec)
    if share < ROTOR_SHARE:
        return None
    wn = abs(s)
    cyl, con = _planar(v, vec)
    planar = np.concatenate([cyl, con])
    return {"shape": shape, "whirl": whirl, "freq_hz": float(s.imag / (2 * math.pi)),
            "damping": float(-s.real / wn), "growth_per_s": float(s.real), "stable": bool(abs(zk) < 1.0),
            "source": source, "_vec": planar / max(float(np.linalg.norm(planar)), 1e-300)}


def classify_modes(v: Mapping[str, Any], z: np.ndarray, vecs: np.ndarray, dt: float, source: str) -> list[dict]:
    """The rotor modes among the oscillatory eigenvalues ``z`` (columns of ``vecs`` their
    eigenvectors' plant part), a degenerate pair labelled in its circular basis (module doc)."""
    z = np.asarray(z, dtype=complex)
    vecs = np.array(vecs, dtype=complex)
    s = np.log(z) / dt
    order = np.argsort(s.imag, kind="stable")
    paired: set[int] = set()
    for i, j in zip(order[:-1], order[1:]):
        if i in paired or j in paired or abs(s[i] - s[j]) > DEGENERATE_REL * abs(s[i]):
            continue
        u_fwd, u_bwd = circular_basis(v, vecs[:, i], vecs[:, j])
        # the eigenvalue whose returned vector leans forward takes the forward vector (they are
        # equal to within DEGENERATE_REL, so either assignment is the same mode pair)
        lean = [abs(np.vdot(u_fwd, vecs[:, k])) - abs(np.vdot(u_bwd, vecs[:, k])) for k in (i, j)]
        first, second = (i, j) if lean[0] >= lean[1] else (j, i)
        vecs[:, first], vecs[:, second] = u_fwd, u_bwd
        paired.update((i, j))
    modes = [m for k in range(len(z)) if (m := _mode(v, z[k], vecs[:, k], dt, source)) is not None]
    return modes


def ordered(modes: list[dict]) -> list[dict]:
    """Modes by frequency; within a degenerate pair (frequencies equal to :data:`DEGENERATE_REL`)
    forward first, whatever order the eigen-solver's round-off put them in."""
    modes = sorted(modes, key=lambda md: md["freq_hz"])
    for k in range(len(modes) - 1):
        a, b = modes[k], modes[k + 1]
        if (a["whirl"], b["whirl"]) == ("backward", "forward") and \
                abs(a["freq_hz"] - b["freq_hz"]) <= DEGENERATE_REL * abs(a["freq_hz"]):
            modes[k], modes[k + 1] = b, a
    return modes


def rc_as_switched(v: Mapping[str, Any], rc: bool | None = None) -> bool:
    """RC in the loop as the kernel runs it (the bearing's rule: with the lift-off logic RC runs
    only together with C_g), or ``rc`` when given."""
    from ..bearing.verdict import effective_switches

    return effective_switches(v)[1] if rc is None else bool(rc)


def blocks_label(v: Mapping[str, Any], rc: bool | None = None, cross: bool | None = None) -> str:
    """"PID + C_g + RC + cross-feedback": the blocks the diagram's loop includes, as switched."""
    cross = bool(v["enable_cross"]) if cross is None else bool(cross)
    parts = ["PID"] + [name for name, on in (("C_g", bool(v["enable_cg"])), ("RC", rc_as_switched(v, rc)),
                                             ("notch", closed_loop.notch_on(v)), ("cross-feedback", cross)) if on]
    return " + ".join(parts) + (", 1-sample delay" if int(v["compute_delay_samples"]) else "")


def modes_at(v: Mapping[str, Any], speed_hz: float, cross: bool | None = None, controller=None,
             rc: bool | None = None, count: bool = True, keep_vectors: bool = False) -> dict:
    """Rotor modes and the stability of the loop at one speed (``controller``: prebuilt,
    see ``closed_loop.channel_controller``; ``rc``: default as switched). With RC and
    ``count=False`` an unstable speed is decided by the first growing pole found
    (:meth:`.repetitive_loop.RCLoop.quick_pole`) and ``unstable_poles`` is then None (≥ 1); the
    full count runs only when none is found."""
    loop = closed_loop.build(v, speed_hz, rc=False, cross=cross, controller=controller)
    m = repetitive_loop.modal(loop)
    z, vecs = m.poles, m.vectors
    nz = np.abs(z) > 1e-12                 # z = 0: pure delays (s = −∞), not modes
    s = np.full(z.shape, -np.inf, dtype=complex)
    s[nz] = np.log(z[nz].astype(complex)) / loop.dt
    osc = np.flatnonzero(nz & (s.imag > 1e-3 * np.abs(s)))
    modes = classify_modes(v, z[osc], vecs[:loop.n_plant, osc], loop.dt, "loop without RC")
    max_z = float(np.max(np.abs(z)))
    out = {"speed_hz": float(speed_hz), "stable": bool(max_z < 1.0), "max_abs_z": max_z,
           "max_abs_z_of": "loop without RC",
           "unstable_poles": int(np.sum(np.abs(z) > 1.0)), "rc": rc_as_switched(v, rc)}
    if out["rc"]:
        rl = repetitive_loop.RCLoop(v, speed_hz, loop, m)
        out["rc_delay_samples"] = rl.n_delay
        zp = None if count else rl.quick_pole()
        if zp is not None:
            n = None
        else:
            n = rl.count_outside()
            zp = rl.locate() if n > 0 else None
        out["unstable_poles"] = n
        out["stable"] = zp is None and n == 0
        if zp is not None or n:
            if zp is not None:
                if abs(zp) > out["max_abs_z"]:
                    out["max_abs_z"], out["max_abs_z_of"] = abs(zp), "RC-loop pole"
                mode = _mode(v, zp, rl.shape_vector(zp), loop.dt, "RC loop")
                if mode is not None:
                    modes.append(mode)
        if not bool(v["enable_cg"]):
            out["stable"] = False
            out["note"] = "RC without C_g integrates the gravity current: the DC ramps"
    elif rc is None and bool(v["enable_rc"]):
        out["note"] = "RC is held off while C_g is off (the lift-off logic): alone it would ramp against gravity"
    # the failing mode of the loop as switched: with RC on, the RC loop's growing pole — the RC-off
    # loop's modes are drawn as what they are ("in_loop": False) and never named as the cause
    if out["rc"]:
        for m in modes:
            if m["source"] != "RC loop":
                m["in_loop"] = False
        failing = [m for m in modes if m["source"] == "RC loop" and not m["stable"]]
    else:
        failing = [m for m in modes if not m["stable"]]
    out["failing_mode"] = max(failing, key=lambda m: m["growth_per_s"]) if failing else None
    out["modes"] = ordered(modes)
    if not keep_vectors:
        _strip_vectors(out)
    return out


def _strip_vectors(row: dict) -> None:
    for m in row["modes"]:
        m.pop("_vec", None)
    if row.get("failing_mode") is not None:
        row["failing_mode"].pop("_vec", None)


#: a mode at the next speed continues a track when its shape's MAC with the track's last point is
#: at least this (forward and backward whirl of one shape are orthogonal: MAC ≈ 0)
MAC_MIN = 0.5


def mac(u: np.ndarray, w: np.ndarray) -> float:
    """Modal assurance criterion of two complex shape vectors: |uᴴw|² / (|u|²·|w|²)."""
    return float(abs(np.vdot(u, w)) ** 2 / max(np.vdot(u, u).real * np.vdot(w, w).real, 1e-300))


def track_modes(rows: list[dict]) -> int:
    """Give every mode a ``track`` id across the speeds: at each step the modes are matched to the
    previous speed's by their shapes' MAC (:func:`mac`, the planar motion at the bearings, whirl
    direction included) with a small frequency penalty, an optimal assignment
    (scipy.optimize.linear_sum_assignment); a pair below :data:`MAC_MIN` starts a new track. Each
    track is labelled with the (shape, whirl) most of its points have (``label_from_track`` marks a
    point whose own classification differed, e.g. in a near-degenerate crossing), so labels do not
    swap where branches cross. Needs the modes' ``_vec``; returns the number of tracks."""
    from scipy.optimize import linear_sum_assignment

    n_tracks = 0
    prev: list[dict] = []
    for row in rows:
        cur = [m for m in row["modes"] if "_vec" in m]
        if prev and cur:
            fmax = max(max(abs(m["freq_hz"]) for m in prev + cur), 1.0)
            cost = np.array([[1.0 - mac(p["_vec"], c["_vec"]) + 0.2 * abs(p["freq_hz"] - c["freq_hz"]) / fmax
                              for c in cur] for p in prev])
            ri, ci = linear_sum_assignment(cost)
            for i, j in zip(ri, ci):
                if mac(prev[i]["_vec"], cur[j]["_vec"]) >= MAC_MIN:
                    cur[j]["track"] = prev[i]["track"]
        # new tracks numbered by frequency, shape and whirl, not by the order the eigenvalue
        # solver returned the modes (a degenerate pair came in either order on other LAPACKs)
        for m in sorted((m for m in cur if "track" not in m),
                        key=lambda m: (round(float(m["freq_hz"]), 4), m["shape"], m["whirl"])):
            m["track"] = n_tracks
            n_tracks += 1
        prev = cur
    votes: dict[int, dict[tuple, int]] = {}
    for row in rows:
        for m in row["modes"]:
            if "track" in m:
                key = (m["shape"], m["whirl"])
                votes.setdefault(m["track"], {})[key] = votes.setdefault(m["track"], {}).get(key, 0) + 1
    for row in rows:
        for m in row["modes"]:
            if "track" in m:
                shape, whirl = max(votes[m["track"]].items(), key=lambda kv: kv[1])[0]
                if (shape, whirl) != (m["shape"], m["whirl"]):
                    m["label_from_track"] = True
                    m["shape"], m["whirl"] = shape, whirl
    return n_tracks


def campbell(v: Mapping[str, Any], speeds_hz=None, cross: bool | None = None) -> dict:
    """Modes at every speed, the unstable stretches and the excitation lines (1×, 2×, 3×)."""
    speeds = SPEEDS_HZ if speeds_hz is None else np.asarray(speeds_hz, dtype=float)
    ctrl = None if closed_loop.speed_dependent(v, False) else closed_loop.channel_controller(v, False, 0.0)
    rows = [modes_at(v, float(sp), cross, ctrl, count=False, keep_vectors=True) for sp in speeds]
    n_tracks = track_modes(rows)
    for r in rows:
        _strip_vectors(r)
    stretches = []
    for r in rows:
        if not r["stable"]:
            if stretches and stretches[-1][1] == prev:
                stretches[-1][1] = r["speed_hz"]
            else:
                stretches.append([r["speed_hz"], r["speed_hz"]])
        prev = r["speed_hz"]
    return {
        "speeds_hz": speeds.tolist(),
        "rows": rows,
        "unstable_stretches_hz": stretches,
        "excitation_orders": [1, 2, 3],
        "tracks": n_tracks,
        "cross_feedback": bool(v["enable_cross"]) if cross is None else bool(cross),
        "rc": rc_as_switched(v),
        "blocks": blocks_label(v, cross=cross),
        "method": ("modes: eigenvalues of the loop without RC; stability with RC: argument principle "
                   "on det(I − F_L·D·(I − k_rc·C_f·S)) (analysis/rotor/repetitive_loop.py)") if rc_as_switched(v)
                  else "eigenvalues of the sampled loop",
    }


def stability_boundary_hz(v: Mapping[str, Any], lo: float = 0.0, hi: float = 400.0, cross: bool | None = None,
                          tol_hz: float = 0.1, rc: bool = False) -> float | None:
    """Lowest speed in [lo, hi] at which the loop (without repetitive control unless ``rc``)
    loses stability (bisection after a 5 Hz scan), or None when stable throughout."""
    grid = np.arange(lo, hi + 1e-9, 5.0)
    prev = lo
    for sp in grid:
        if not modes_at(v, float(sp), cross, rc=rc)["stable"]:
            a, b = prev, float(sp)
            if a == b:
                return a
            while b - a > tol_hz:
                m = 0.5 * (a + b)
                if modes_at(v, m, cross, rc=rc)["stable"]:
                    a = m
                else:
                    b = m
            return b
        prev = float(sp)
    return None


def rc_loop_stable(v: Mapping[str, Any], speed_hz: float, cross: bool | None = None, controller=None) -> bool:
    """Whether the whole rotor's loop with RC on (the other blocks as switched) is stable at
    ``speed_hz``: no growing pole found by :meth:`.repetitive_loop.RCLoop.quick_pole` and none
    counted outside the unit circle. Never without C_g (RC alone integrates the gravity current).
    The test of :func:`rc_speed_bands` at each speed; ``controller``: prebuilt, as :func:`modes_at`."""
    if not bool(v["enable_cg"]):
        return False
    vv = dict(v, enable_rc=True)
    loop = closed_loop.build(vv, speed_hz, rc=False, cross=cross, controller=controller)
    rl = repetitive_loop.RCLoop(vv, speed_hz, loop)
    return rl.quick_pole() is None and rl.count_outside() == 0


def rc_speed_bands(v: Mapping[str, Any], step_hz: float = 5.0, tol_hz: float = 0.25,
                   cross: bool | None = None) -> list[list[float]]:
    """Speeds (the speed_hz range) at which the whole rotor's loop with RC on (the other blocks as
    switched) is stable (:func:`rc_loop_stable`) on a ``step_hz`` grid, edges bisected to ``tol_hz``."""
    from ...bearing.params import SPACE

    from ..common import stable_bands

    if not bool(v["enable_cg"]):
        return []
    p = SPACE["speed_hz"]
    vv = dict(v, enable_rc=True)
    ctrl = None if closed_loop.speed_dependent(vv, False) else closed_loop.channel_controller(vv, False, 0.0)
    bands, _ = stable_bands(lambda speed: rc_loop_stable(vv, speed, cross, ctrl),
                            np.arange(p.low, p.high + 1e-9, step_hz), tol_hz)
    return bands
