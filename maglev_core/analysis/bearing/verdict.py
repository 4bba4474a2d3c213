"""One stability verdict for the bearing loop exactly as it is simulated (issue 8).

The loop is the sampled one the kernel runs — PID, C_g, repetitive control (RC) and the
computation delay as switched and set now — built from the kernel's own blocks (the same
builders as :mod:`.loops` and :mod:`.frequency`). Its cost does not grow with the length of
the RC delay line (≈ 1000 samples at 20 Hz), because the delay is never put into a matrix:

* The loop without RC is small (≤ 12 states): its closed-loop poles come from eigenvalues.
  This part carries the open-loop unstable pole of the magnetic plant (negative stiffness)
  and the integrators; the eigenvalues count its unstable modes exactly.
* With RC, the closed-loop characteristic polynomial factors exactly as
  Δ(z) = Δ₀(z) · χ(z) · den(F_L)·den(C_f)·z^(n+1) with χ = 1 − F_L·D·(1 − k_rc·C_f·S_i)
  (the identity of :mod:`.frequency`; Δ₀ is the loop without RC). The poles of χ are poles of
  S_i (zeros of Δ₀), of F_L and C_f, and z = 0; they cancel in the product. So the number of
  closed-loop poles outside a circle |z| = r is, by the argument principle,

      #{eig(A₀) : |z| > r} + #{poles of F_L, C_f : |z| > r} − (1/2π)·Δ arg χ(r·e^{jθ}),

  the winding taken over the whole circle (= twice θ ∈ [0, π], by conjugate symmetry;
  χ → 1 as z → ∞). D(z) = ((1−f) + f·z⁻¹)·z⁻ⁿ is evaluated directly at each point.
  Where |F_L·D·(1 − k_rc·C_f·S_i)| < 1, Re χ > 0 and the phase cannot wrap; only where it is
  ≥ 0.8 is the grid refined to follow z⁻ⁿ (π/8 per step). That band ends where |F_L| falls
  (≈ 1 kHz), so the grid stays at a few thousand points at every speed.
* On the unit circle, χ has the structural DC zero (F_L(1) = D(1) = 1 and S_i(1) = 0 when an
  integrator is on); χ·z/(z − 1) removes it there. That mode is the split of the DC voltage
  between C_g and the RC (a constant); without C_g it ramps against gravity (unstable).

Levels: ``unstable`` when a closed-loop pole lies outside the unit circle (or RC without
C_g: the DC ramp); ``marginal`` when a mode decays slower than :data:`SLOW_DECAY_PER_S`
(counted on the circle r = e^(−σh)) or the sensitivity peak is in ISO 14839-3 zone D;
``stable`` otherwise. The offending (or slowest) pole is located by Newton's method on
χ·Π(z − p₀) from the grid's minima of |χ|, or taken from the eigenvalues without RC.

The clearance margin (:func:`clearance`) adds the radial zero-power offset to the predicted
orbit (the closed loop's response to the runout and unbalance harmonics) and compares it with
the backup-bearing clearance.
"""

from __future__ import annotations

import copy
import math
from typing import Any, Mapping

import numpy as np

from ...bearing import chain, plant, repetitive
from ..common import iso_zone, newton_step, split_dc_mode, stable_bands, stable_interval, track_bands
from . import statespace
from .components import Components, Laws, delay_line

#: a mode decaying slower than this (1/s, i.e. τ > 0.5 s) makes the verdict "marginal"
SLOW_DECAY_PER_S = 2.0
#: |F_L·D·G| at or above this on the coarse grid: refine the grid to follow z^-n
REFINE_ABOVE = 0.8
#: phase step of z^-n allowed in the refined band
PHASE_STEP = math.pi / 8
#: the coarse grid of θ = ωh on (0, π]: log-spaced near DC (slow modes), linear above
COARSE_TH = np.unique(np.concatenate([np.geomspace(1e-7, 0.05, 1500), np.linspace(0.0, math.pi, 1500)[1:]]))
#: Newton steps per start (the named pole converges within about 12 over the verdict grid, and
#: 18 names the same pole as 50 in 80 random settings;
#: starts that wander are dropped after this many)
NEWTON_STEPS = 18
#: a start has converged when its Newton step is below this (|z| ≈ 1)
NEWTON_TOL = 1e-10
#: blocks whose law follows the rotor speed (the notch may track a multiple of it)
_SPEED_DEPENDENT = frozenset({"notch"})
#: the orbit may use this share of the clearance before the verdict warns
CLEARANCE_WARN = 0.8


# ------------------------------------------------------------------------------ the loop
def effective_switches(v: Mapping[str, Any]) -> tuple[bool, bool]:
    """(C_g, RC) as the kernel runs them once switched on: with the lift-off logic the RC runs
    only together with C_g (``bearing/kernel.py``; alone its DC integration ramps)."""
    cg = bool(v["enable_cg"])
    rc = bool(v["enable_rc"]) and (cg or not bool(v.get("liftoff_logic", False)))
    return cg, rc


def enabled_as_simulated(v: Mapping[str, Any]) -> frozenset:
    """The chain's enabled set of the loop the kernel runs at ``v`` (RC held off without C_g
    under the lift-off logic): what every view of "the loop as simulated" must use."""
    return _enabled(v, *effective_switches(v))


def _enabled(v: Mapping[str, Any], cg: bool, rc: bool) -> frozenset:
    """The chain's enabled set of the loop as simulated (every switchable block as set —
    the notch too —, with C_g and RC as the kernel runs them)."""
    return chain.enabled(v, off=("cg", "rc")) | {name for name, on in (("cg", cg), ("rc", rc)) if on}


_circles: dict = {}


def _circle(r: float, th: np.ndarray) -> np.ndarray:
    """r·e^{jθ} of the fixed coarse grid (cached per r)."""
    hit = _circles.get(r)
    if hit is None:
        if len(_circles) > 64:
            _circles.clear()
        hit = _circles[r] = r * np.exp(1j * th)
    return hit


class SampledLoop:
    """The loop as simulated, evaluable at any complex z: every enabled block of the chain
    (bearing/chain.py) — PID, C_g, RC, the notch, the computation delay — from the blocks'
    own laws (:mod:`.components`, :mod:`.statespace`; pure numpy)."""

    def __init__(self, v: Mapping[str, Any], cg: bool | None = None, rc: bool | None = None,
                 kg: float | None = None, krc: float | None = None, speed_hz: float | None = None,
                 delay: int | None = None):
        cg_eff, rc_eff = effective_switches(v)
        self.cg = cg_eff if cg is None else bool(cg)
        self.rc = rc_eff if rc is None else bool(rc)
        self.kg = float(v["kg"]) if kg is None else float(kg)
        self.krc = float(v["krc"]) if krc is None else float(krc)
        self.delay = int(v["compute_delay_samples"]) if delay is None else int(delay)
        self.v = {**v, "kg": self.kg, "krc": self.krc}
        self.enabled = _enabled(v, self.cg, self.rc)
        self.dt = 1.0 / v["sample_rate_hz"]
        self.ks = v["sensor_gain_V_per_m"]
        dt = self.dt
        self.filter_poles = np.array([-d[1] / d[0] for d in (repetitive.lowpass_polys(v["omega_L_rad_s"], dt)[1],
                                                             repetitive.lead_polys(v["amp_bandwidth_rad_s"], v["kop"], dt)[1])])
        self.dc_zero = self.rc and (v["ki"] != 0 or (self.cg and self.kg != 0))
        self._poles0_key = None
        self._laws_key = None
        self.set_speed(float(v["speed_hz"]) if speed_hz is None else float(speed_hz))

    def set_speed(self, speed_hz: float) -> None:
        """Move the loop to ``speed_hz``: the delay line (eq. 14, as the simulator retunes it)
        and any block that follows the speed (a tracking notch)."""
        self.speed_hz = float(speed_hz)
        self.v["speed_hz"] = self.speed_hz
        self.n_delay = repetitive.delay_samples(self.speed_hz, self.v["omega_L_rad_s"], self.dt)
        self._grid = None
        self._circles: dict = {}
        key = (self.speed_hz if (self.enabled & _SPEED_DEPENDENT) else None,)
        if self._poles0_key != key:
            self._poles0 = None
            self._poles0_key = key
        if self._laws_key != key:
            self.laws = Laws(self.v, self.delay)
            self._laws_key = key

    @property
    def poles0(self) -> np.ndarray:
        """Closed-loop poles of the loop without RC (eigenvalues, :mod:`.statespace`)."""
        if self._poles0 is None:
            self._poles0 = np.linalg.eigvals(statespace.closed_loop_matrix(self.v, self.enabled, self.delay))
        return self._poles0

    @property
    def states(self) -> int:
        """Number of states of the full sampled loop (the RC delay line as states: ⌊N⌋ + 3 of
        the internal model and 1 of C_f, bearing/repetitive.py), without building it."""
        n0 = statespace.closed_loop_matrix(self.v, self.enabled, self.delay).shape[0]
        return n0 + (math.floor(self.n_delay) + 4 if self.rc else 0)

    @property
    def name(self) -> str:
        """"PID + C_g + RC + notch, 1-sample delay": the enabled blocks' labels (chain.py)."""
        labels = [b.label for b in chain.CONTROLLER if b.switch and b.name in self.enabled]
        return " + ".join(["PID"] + labels) + (", 1-sample delay" if self.delay else "")

    # -- responses at points z ------------------------------------------------------------
    def static(self, z: np.ndarray, grid_key: Any = None) -> Components:
        """Every block but the delay line D at points z (:func:`.components.sampled_at`)."""
        return self.laws.at(z, grid_key)

    def delay_line(self, z: np.ndarray) -> np.ndarray:
        """D(z) = ((1−f) + f·z⁻¹)·z⁻ⁿ of the kernel's interpolated delay, evaluated directly."""
        return delay_line(self.n_delay, z)

    def _fg(self, comp: Components) -> np.ndarray:
        """F_L·(1 − k_rc·N·C_f·S_i): χ = 1 − D·(this)."""
        return comp.fl * (1.0 - comp.rc_return(self.enabled, self.krc))

    def parts(self, z: np.ndarray) -> Components:
        """All blocks at z, with the delay line."""
        comp = self.static(z)
        comp.d = self.delay_line(np.asarray(z, dtype=complex))
        return comp

    def chi(self, z: np.ndarray) -> np.ndarray:
        z = np.asarray(z, dtype=complex)
        return 1.0 - self.delay_line(z) * self._fg(self.static(z))

    # -- counting --------------------------------------------------------------------------
    def _coarse(self, r: float) -> tuple[np.ndarray, np.ndarray]:
        """The coarse grid θ and F_L·G on |z| = r (each block's response cached per grid)."""
        return COARSE_TH, self._fg(self.static(_circle(r, COARSE_TH), ("coarse", r)))

    def _extra(self) -> np.ndarray:
        """Refinement of the coarse grid where |F_L·G| ≥ 0.8 (|D| ≤ 1 on the unit circle, so
        |F_L·D·G| < 0.8 elsewhere, Re χ > 0 and the phase cannot wrap there): steps of π/8
        of z⁻ⁿ. The band is narrower for r > 1 (|z⁻ⁿ| < 1); for the slightly smaller r of the
        slow-mode test |z⁻ⁿ| ≤ e^(σ·n·h) ≈ 1.1, inside the threshold's margin."""
        if self._grid is not None:
            return self._grid
        th, fg = self._coarse(1.0)
        big = np.abs(fg) >= REFINE_ABOVE
        flag = big[:-1] | big[1:]
        step = PHASE_STEP / (self.n_delay + self.delay + 2)
        extra = [np.linspace(th[i], th[i + 1], int(math.ceil((th[i + 1] - th[i]) / step)) + 1)[1:-1]
                 for i in np.flatnonzero(flag) if th[i + 1] - th[i] > step]
        self._grid = np.concatenate(extra) if extra else np.zeros(0)
        return self._grid

    def grid(self, r: float = 1.0) -> np.ndarray:
        """θ ∈ (0, π]: the coarse grid plus the refinement (sorted)."""
        return np.sort(np.concatenate([COARSE_TH, self._extra()])) if self.rc else COARSE_TH

    def chi_on_circle(self, r: float) -> tuple[np.ndarray, np.ndarray]:
        """(θ, χ(r·e^{jθ})) on the grid, sorted by θ (kept until the speed changes)."""
        hit = self._circles.get(r)
        if hit is None:
            hit = self._circles[r] = self._chi_on_circle(r)
        return hit

    def _chi_on_circle(self, r: float) -> tuple[np.ndarray, np.ndarray]:
        th_c, fg_c = self._coarse(r)
        th_e = self._extra()
        if th_e.size:
            fg = np.concatenate([fg_c, self._fg(self.static(r * np.exp(1j * th_e)))])
            th = np.concatenate([th_c, th_e])
        else:
            fg, th = fg_c, th_c
        z = _circle(r, th) if th is COARSE_TH else r * np.exp(1j * th)
        chi = 1.0 - fg * delay_line(self.n_delay, z, r, th)
        if th_e.size:
            order = np.argsort(th, kind="stable")
            return th[order], chi[order]
        return th, chi

    def winding(self, r: float = 1.0) -> tuple[int, np.ndarray, np.ndarray]:
        """−(1/2π)·Δarg over the full circle |z| = r of χ (× z/(z−1) on the unit circle when
        the DC zero is structural). Returns (count, θ grid, χ on it)."""
        th, chi = self.chi_on_circle(r)
        if self.dc_zero and r == 1.0:
            z = _circle(r, th) if th is COARSE_TH else r * np.exp(1j * th)
            f = chi * z / (z - 1.0)
        else:
            f = chi
        ph = np.unwrap(np.angle(f))
        return int(round(-(ph[-1] - ph[0]) / math.pi)), th, chi

    def count_outside(self, r: float = 1.0) -> int:
        """Closed-loop poles with |z| > r (the DC mode excluded when r = 1)."""
        n0 = int(np.sum(np.abs(self.poles0) > r))
        if not self.rc:
            return n0
        w, *_ = self.winding(r)
        nf = int(np.sum(np.abs(self.filter_poles) > r))
        return n0 + nf + w

    # -- locating a pole --------------------------------------------------------------------
    def _char(self, z: np.ndarray) -> np.ndarray:
        """χ·Π(z − p₀): analytic near the unit circle, zeros = the RC loop's poles."""
        return self.chi(z) * np.prod(z[:, None] - self.poles0[None, :], axis=1)

    def locate(self, circles: list, outside: float, k: int = 24, extra: np.ndarray | None = None) -> complex | None:
        """Newton (all starts at once) from the deepest minima of |χ| on each of ``circles``
        (``(θ, χ, r)`` as :meth:`chi_on_circle` gives) and ``extra`` starting points; the
        converged root of largest |z| beyond ``outside`` (the structural DC zero excluded).
        Each start follows its own iteration: a start that has converged leaves the batch."""
        starts = []
        for th, chi, r in circles:
            a = np.abs(chi)
            loc = np.flatnonzero((a[1:-1] <= a[:-2]) & (a[1:-1] <= a[2:])) + 1
            loc = loc[np.argsort(a[loc])][:k]
            starts.append(r * np.exp(1j * th[loc]))
        if extra is not None:
            starts.append(np.asarray(extra, dtype=complex))
        z = np.concatenate(starts) if starts else np.zeros(0, complex)
        if z.size == 0:
            return None
        done = np.zeros(z.size, bool)
        failed = np.zeros(z.size, bool)
        with np.errstate(all="ignore"):
            for _ in range(NEWTON_STEPS):
                act = np.flatnonzero(~(done | failed))
                if act.size == 0:
                    break
                za = z[act]
                dz = newton_step(self._char, za)
                bad = ~np.isfinite(dz)
                dz[bad] = 0.0
                zn = za - dz
                # a start heading for a root another start has reached adds nothing; one that
                # wanders off the annulus where the named pole can be (|z|⁻ⁿ > e³⁰ inside: far
                # faster than the slowest mode) or onto the structural DC zero (excluded
                # below) is not it either
                if done.any():
                    bad |= np.min(np.abs(zn[:, None] - z[done][None, :]), axis=1) < 1e-8
                az = np.abs(zn)
                bad |= (az > 3.0) | (np.abs(zn - 1.0) < 1e-6) | ((self.n_delay + 1) * -np.log(az) > 30.0)
                if outside > 0:     # looking for a growing pole: a start well inside is heading elsewhere
                    bad |= az < outside - 0.05
                failed[act[bad]] = True
                z[act] = zn
                done[act[(np.abs(dz) < NEWTON_TOL) & ~bad]] = True
            # a converged root must be a zero of χ itself (not a cancelled pole of S_i)
            ok = done & np.isfinite(z)
            ok[ok] &= np.abs(self.chi(z[ok])) < 1e-6
        ok &= (np.abs(z - 1.0) > 1e-7) & (np.abs(z) > outside)
        if not ok.any():
            return None
        best = z[ok][int(np.argmax(np.abs(z[ok])))]
        return complex(best.real, abs(best.imag))


def _pole_words(z: complex, dt: float) -> tuple[float, float]:
    s = complex(np.log(z)) / dt
    return abs(s.imag) / (2 * math.pi), s.real


def _slowest_eig(poles: np.ndarray, dt: float, exclude_dc: bool) -> complex:
    p = np.asarray(poles, dtype=complex)
    if exclude_dc:
        p, _ = split_dc_mode(p, True)
    return complex(p[int(np.argmax(np.abs(p)))])


_LINEAR_KEYS: tuple | None = None
_memo: dict = {}


def _memo_key(v: Mapping[str, Any], override: Mapping[str, Any]) -> tuple:
    """The values the linear verdict reads (the Params of the chain's linear blocks, chain.py)."""
    global _LINEAR_KEYS
    if _LINEAR_KEYS is None:
        _LINEAR_KEYS = tuple(sorted(chain.linear_params()))
    return tuple(v.get(k) for k in _LINEAR_KEYS) + tuple(sorted(override.items()))


def linear_verdict(v: Mapping[str, Any], loop: SampledLoop | None = None, pole: bool = True, **override) -> dict:
    """The linear verdict for the loop as simulated at ``v`` (``override``: cg, rc, kg, krc,
    speed_hz, delay). JSON-ready: ``level``, ``reason``, ``unstable_poles``, ``pole``
    (frequency, growth, |z|), ``sensitivity_peak_db``, ``iso_zone``, ``loop``, ``method``.

    With ``pole=False`` the slowest pole is located only where the reason names it (not when
    the verdict is marginal by the ISO zone alone): the scenario report's use, which needs the
    level and the reason only. Remembered per set of the values it reads (a sweep of the
    unbalance, the clearance or the duration asks the same question at every point); a copy
    is returned."""
    key = _memo_key(v, override) + (bool(pole),)
    hit = _memo.get(key)
    if hit is None:
        hit = _linear_verdict(v, SampledLoop(v, **override) if loop is None else loop, override, bool(pole))
        if len(_memo) >= 256:
            _memo.clear()
        _memo[key] = hit
    return copy.deepcopy(hit)


def _linear_verdict(v: Mapping[str, Any], lp: SampledLoop, override: Mapping[str, Any], pole: bool) -> dict:
    dt = lp.dt
    name = lp.name
    out: dict[str, Any] = {"level": "stable", "reason": "", "loop": name,
                           "method": "argument principle (RC) + eigenvalues (loop without RC)" if lp.rc
                           else "eigenvalues", "unstable_poles": 0, "pole": None,
                           "sensitivity_peak_db": math.nan, "iso_zone": None,
                           "speed_hz": lp.speed_hz, "kg": lp.kg, "krc": lp.krc, "delay_samples": lp.n_delay}
    n_out = lp.count_outside(1.0)
    out["unstable_poles"] = n_out
    if n_out > 0:
        n0 = int(np.sum(np.abs(lp.poles0) > 1.0))
        z = None
        if lp.rc:   # |z| = e^(growth·h): about 10, 80, 240 1/s at 20 kHz
            z = lp.locate([lp.chi_on_circle(r) + (r,) for r in (1.0005, 1.004, 1.012)], 1.0)
        if z is None and n0:
            z = _slowest_eig(lp.poles0, dt, False)
        out["level"] = "unstable"
        out["reason"] = f"{n_out} pole{'s' if n_out > 1 else ''} outside the unit circle"
        if z is not None:
            f_hz, growth = _pole_words(z, dt)
            out["pole"] = {"f_hz": f_hz, "growth_per_s": growth, "z_abs": abs(z)}
            out["reason"] += f"; the fastest-growing pole at {f_hz:.1f} Hz grows at {growth:.3g} 1/s"
        return out
    if lp.rc and not lp.cg:
        out["level"] = "unstable"
        out["reason"] = "repetitive control without C_g integrates the gravity current: DC ramps"
        return out
    if bool(v["enable_rc"]) and not lp.rc and override.get("rc") is None:
        out["note"] = "RC is held off while C_g is off (the lift-off logic): alone it would ramp against gravity"
    # slowest mode: decaying slower than SLOW_DECAY_PER_S?
    r_slow = math.exp(-SLOW_DECAY_PER_S * dt)
    n_slow = lp.count_outside(r_slow) - (1 if lp.dc_zero else 0)
    # sensitivity peak at u (ISO 14839-3), on the grid of the count
    th = np.unique(np.concatenate([np.geomspace(2 * math.pi * 1.0 * dt, math.pi, 1500),
                                   np.linspace(0.01, math.pi, 500)]))
    loop = lp.parts(np.exp(1j * th)).loop(lp.enabled, lp.krc)
    with np.errstate(all="ignore"):
        sens = np.abs(1.0 / (1.0 + loop))
    sens = sens[np.isfinite(sens)]
    peak_db = 20 * math.log10(float(np.max(sens)))
    out["sensitivity_peak_db"], out["iso_zone"] = peak_db, iso_zone(peak_db)
    # the slowest pole: the reason names it unless the verdict is marginal by the ISO zone alone
    if pole or n_slow > 0 or out["iso_zone"] != "D":
        if lp.rc:
            # starts on circles a little inside the unit circle, and the poles of the loop
            # without RC (RC moves them, it does not create the slow integrator modes)
            circles = [lp.chi_on_circle(rr) + (rr,) for rr in (math.exp(-sigma * dt) for sigma in (SLOW_DECAY_PER_S, 20.0, 60.0))]
            z = lp.locate(circles, 0.0, extra=1.0001 * lp.poles0[np.abs(lp.poles0) < 1.0])
        else:
            z = _slowest_eig(lp.poles0, dt, False)
        if z is not None:
            f_hz, growth = _pole_words(z, dt)
            out["pole"] = {"f_hz": f_hz, "growth_per_s": growth, "z_abs": abs(z)}
    else:
        out["pole_note"] = "not located (pole=False; the reason does not name it)"
    msgs = []
    if n_slow > 0:
        msgs.append(f"{n_slow} mode{'s' if n_slow > 1 else ''} decay slower than {SLOW_DECAY_PER_S:g} 1/s"
                    + (f" (pole at {out['pole']['f_hz']:.1f} Hz, {-out['pole']['growth_per_s']:.3g} 1/s)"
                       if out["pole"] else ""))
    if out["iso_zone"] == "D":
        msgs.append(f"sensitivity peak {peak_db:.1f} dB (ISO zone D): stable, but little robustness")
    if msgs:
        out["level"] = "marginal"
        out["reason"] = "; ".join(msgs)
    else:
        slow = (f"slowest mode {out['pole']['f_hz']:.1f} Hz decays at {-out['pole']['growth_per_s']:.3g} 1/s; "
                if out["pole"] else "")
        out["reason"] = f"{slow}sensitivity peak {peak_db:.1f} dB (ISO zone {out['iso_zone']})"
    return out


def verdict(v: Mapping[str, Any], forecast: bool = True, live: bool = False, pole: bool = True, **override) -> dict:
    """The one verdict: :func:`linear_verdict` plus the clearance margin (:func:`clearance`)
    and, with ``forecast``, the simulated switch-on transient (:func:`switch_on_forecast`;
    ``live``: as a user's tick while running, else as the scheduled switch-on).

    ``expect`` is what the simulation should do: ``"grows"`` (a pole outside the unit circle),
    ``"touches down"`` (stable, but the steady offset + orbit or the switch-on transient
    reaches the backup bearing), ``"settles"`` otherwise. ``level`` stays the linear one;
    ``warning`` is the text to show before the setting or the switch-on touches down."""
    out = linear_verdict(v, pole=pole, **override)
    out["clearance"] = clearance(v, **override) if out["level"] != "unstable" else None
    out["forecast"] = None
    if forecast and out["level"] != "unstable" and (v["enable_cg"] or v["enable_rc"]) and not override:
        out["forecast"] = switch_on_forecast(v, live=live)
    out["warning"] = None
    if out["level"] == "unstable":
        out["expect"] = "grows"
    elif out["clearance"]["total_um"] >= out["clearance"]["clearance_um"]:
        out["expect"] = "touches down"
        out["warning"] = "the steady orbit reaches the backup bearing: " + out["clearance"]["text"]
    elif out["forecast"] is not None and out["forecast"]["touchdown"]:
        out["expect"] = "touches down"
        out["warning"] = out["forecast"]["text"]
    else:
        out["expect"] = "settles"
        if out["clearance"]["warn"]:
            out["warning"] = out["clearance"]["text"]
    return out


def rc_speed_bands(v: Mapping[str, Any], step_hz: float = 5.0, tol_hz: float = 0.25) -> dict:
    """Rotor speeds (the speed_hz range) at which the loop as set, *with RC on*, is stable:
    the same count as :func:`linear_verdict`, with the delay retuned per speed. Band edges
    bisected to ``tol_hz``. ``{"bands_hz": [[lo, hi], ...], "krc"}``."""
    from ...bearing.params import SPACE

    p = SPACE["speed_hz"]
    lp = SampledLoop(v, rc=True, cg=bool(v["enable_cg"]))
    if not lp.cg:
        return {"bands_hz": [], "krc": lp.krc, "why": "RC without C_g ramps against gravity at every speed"}

    def ok(speed: float) -> bool:
        lp.set_speed(speed)
        return lp.count_outside(1.0) == 0

    bands, _ = stable_bands(ok, np.arange(p.low, p.high + 1e-9, step_hz), tol_hz)
    return {"bands_hz": bands, "krc": lp.krc}


def kg_range(v: Mapping[str, Any], kg_max: float = 5000.0) -> dict:
    """Stable interval of k_g containing the current one (or the nearest) for the loop as
    switched, by the verdict's count (:func:`..common.stable_interval`: grid, then the edges
    refined on the count, a step function). ``{"range": [lo, hi] | None, "loop"}``."""

    def bad(kg: float) -> float:
        return SampledLoop(v, kg=kg).count_outside(1.0) - 0.5

    grid = np.concatenate([[0.0, 1.0], np.linspace(50.0, kg_max, 34)])
    return {"range": stable_interval(bad, float(v["kg"]), grid, xtol=2e-5),
            "loop": SampledLoop(v, cg=True, delay=0).name}     # k_g acts through C_g


#: the parameters whose stable range the dashboard marks on their slider (issue 21); k_g's is
#: :func:`kg_range` (the stability panel's), the others :func:`track_range`
TRACKED = ("kp", "ki", "kd", "kg", "krc", "omega_L_rad_s", "speed_hz")


def stable_as_simulated(lp: SampledLoop) -> bool:
    """The verdict's boundary: no closed-loop pole outside the unit circle, and not RC without
    C_g (its DC ramp) — :func:`linear_verdict` says "unstable" exactly when this is False."""
    return lp.count_outside(1.0) == 0 and not (lp.rc and not lp.cg)


def track_range(v: Mapping[str, Any], name: str) -> dict:
    """Where along ``name``'s slider track (its Param's range and scale) the loop as simulated is
    stable, every other value as in ``v``: ``{"bands": [[lo, hi], …], "name"}`` by the verdict's
    own count (:func:`stable_as_simulated`), edges to half a track position. k_g's is
    :func:`kg_range`'s interval (the one the stability panel shows)."""
    from ...bearing.params import SPACE

    p = SPACE[name]
    if name == "kg":
        r = kg_range(v)["range"]
        return {"bands": [r] if r is not None else [], "name": name}
    if name == "speed_hz":       # one loop, moved along the speed (the delay line retuned)
        lp = SampledLoop(v)

        def ok(x: float) -> bool:
            lp.set_speed(x)
            return stable_as_simulated(lp)
    else:
        def ok(x: float) -> bool:
            return stable_as_simulated(SampledLoop({**v, name: x}))
    return {"bands": track_bands(ok, p), "name": name}


def full_eigenvalue_count(v: Mapping[str, Any], **override) -> int:
    """Reference for tests: poles outside the unit circle from the full state matrix
    (:func:`.loops.sampled_loop`, DC mode excluded). Cost grows as n³ with the delay line."""
    from . import loops

    lp = SampledLoop(v, **override)
    full = loops.sampled_loop(v, lp.enabled, delay=lp.delay, kg=lp.kg, krc=lp.krc, speed_hz=lp.speed_hz)
    p = full.poles()
    if lp.rc:
        p, _ = split_dc_mode(p, True)
    return int(np.sum(np.abs(p) > 1.0 + 1e-12))


# ------------------------------------------------------------------------------ clearance
def orbit_harmonics_um(lp: SampledLoop) -> list[dict]:
    """Steady orbit radius per speed harmonic (1×–3×): the closed loop's response of x to the
    sensor runout (eq. 3) and, at 1×, the unbalance force (eq. 1-2). Y repeats X 90° later, so
    each harmonic is a circle of radius |X_h|. With RC the internal model's poles sit on the
    harmonics (F_L·D = 1 there), so numerator and denominator are multiplied by (1 − F_L·D)."""
    v = lp.v
    w = 2 * math.pi * lp.speed_hz
    f_unb = v["mass_kg"] * v["unbalance_um"] * 1e-6 * w * w
    chi_unb = math.radians(v["unbalance_phase_deg"]) + 0.5 * w * lp.dt
    out = []
    for h in (1, 2, 3):
        th = h * w * lp.dt
        if th >= math.pi:
            break
        z = np.array([np.exp(1j * th)])
        b = lp.parts(z)
        n = b.series(lp.enabled)
        n = 1.0 if n is None else n                      # the series blocks on u (notch)
        cx = -lp.ks * b.ct * n
        q = b.fl * b.d if lp.rc else np.zeros_like(z)
        krc = lp.krc * n if lp.rc else 0.0
        ctcg = b.ct * b.cg * n if lp.cg else np.zeros_like(z)
        den = (1 - cx * b.px - ctcg * b.pi) * (1 - q) + krc * b.cf * q * b.pi
        xr = v[f"runout{h}_um"] * 1e-6 * (-1j) * np.exp(1j * math.radians(v[f"runout{h}_phase_deg"]))
        force = f_unb * np.exp(1j * chi_unb) if h == 1 else 0.0
        num = cx * xr * (1 - q) + (cx * b.pxf * (1 - q) + (ctcg * (1 - q) - krc * b.cf * q) * b.pif) * force
        x = b.px * num / den + b.pxf * force
        out.append({"harmonic": h, "f_hz": h * lp.speed_hz, "radius_um": float(abs(x[0]) * 1e6)})
    return out


def steady_offset_um(v: Mapping[str, Any], cg: bool, rc: bool) -> float:
    """Radial steady offset: with C_g (or RC) the DC current goes to zero and the rotor sits
    where the permanent magnets carry gravity, on both axes (gravity at 45°): √2·G/(2·k_x)·√2/2…
    i.e. √2 × the per-axis zero-power offset; with the PID integrator alone it is centred."""
    if cg or rc:
        return math.sqrt(2.0) * plant.zero_power_offset_um(v)
    return 0.0


def clearance(v: Mapping[str, Any], loop: SampledLoop | None = None, **override) -> dict:
    """How much of the backup-bearing clearance the steady offset plus the predicted orbit uses
    (radially): ``{"offset_um", "orbit_um", "total_um", "clearance_um", "used_pct", "warn",
    "text"}``. The orbit is the sum of the harmonic radii (an upper bound of its extent)."""
    lp = SampledLoop(v, **override) if loop is None else loop
    harm = orbit_harmonics_um(lp)
    offset = steady_offset_um(v, lp.cg, lp.rc)
    orbit = sum(h["radius_um"] for h in harm)
    total = offset + orbit
    c = float(v["clearance_um"])
    used = 100.0 * total / c
    warn = total >= CLEARANCE_WARN * c
    text = (f"offset {offset:.1f} µm + orbit {orbit:.1f} µm = {total:.1f} µm of the {c:g} µm clearance "
            f"({used:.0f} %)")
    if total >= c:
        text += " — the steady orbit reaches the backup bearing: expect touchdown"
    elif warn:
        text += f" — above {100 * CLEARANCE_WARN:.0f} %: a transient may touch down"
    return {"offset_um": offset, "orbit_um": orbit, "harmonics": harm, "total_um": total,
            "clearance_um": c, "used_pct": used, "warn": bool(warn), "text": text}


def switch_on_forecast(v: Mapping[str, Any], duration_s: float = 0.3, live: bool = False) -> dict:
    """The switch-on transient, simulated: the bearing kernel from the PID-only steady state,
    the enabled low-power parts switched on at t = 0 — as the scheduled switch-on at the enable
    time does (a step, the paper's experiment), or with ``live`` as a user's tick while running
    does (ramped over switch_ramp_s) — for ``duration_s`` (plus the ramp). Returns the peak
    radius, whether it touched down and the text for the warning. A simulation, not a linear
    estimate: the transient's peak depends on the clamps and the contact."""
    from ...bearing.simulator import Simulator

    vv = dict(v, enable_at_s=0.0, warmup_s=min(float(v["warmup_s"]), 0.2))
    if live:
        vv.update(enable_cg=False, enable_rc=False)
        duration_s += float(v.get("switch_ramp_s", 0.0))
    sim = Simulator(vv)
    if live:
        sim.set("enable_cg", v["enable_cg"])
        sim.set("enable_rc", v["enable_rc"])
    tr = sim.advance(int(round(duration_s / sim.dt_s)))
    r = np.hypot(tr["x_um"], tr["y_um"])
    j = int(np.argmax(r))
    touched = bool(sim.status()["touchdown"])
    c = float(v["clearance_um"])
    parts = " + ".join(p for p, on in (("C_g", v["enable_cg"]), ("RC", v["enable_rc"])) if on) or "nothing"
    when = "now, while it runs" if live else "at the scheduled time"
    text = (f"switching {parts} on {when}, from PID only: the orbit peaks at {r[j]:.0f} µm, "
            f"{tr['t_s'][j]:.2f} s later")
    if touched:
        text += " — **it touches down**"
    elif r[j] >= CLEARANCE_WARN * c:
        text += f" ({100 * r[j] / c:.0f} % of the clearance)"
    return {"peak_um": float(r[j]), "peak_t_s": float(tr["t_s"][j]), "touchdown": touched,
            "clearance_um": c, "text": text}
