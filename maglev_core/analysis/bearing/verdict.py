"""One stability verdict for the bearing loop exactly as it is simulated (issue 8).

The loop is the sampled one the kernel runs — PID, C_g, repetitive control (RC) and the
computation delay as switched and set now — built from the kernel's own blocks (the same
builders as :mod:`.loops` and :mod:`.frequency`). Its cost does not grow with the length of
the RC delay line (≈ 1000 samples at 20 Hz), because the delay is never put into a matrix:

* The loop without RC is small (≤ 9 states): its closed-loop poles come from eigenvalues.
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

import math
from typing import Any, Mapping

import numpy as np

from ...bearing import integral_feedback, pid, plant, repetitive
from ..common import iso_zone
from . import loops

#: a mode decaying slower than this (1/s, i.e. τ > 0.5 s) makes the verdict "marginal"
SLOW_DECAY_PER_S = 2.0
#: |F_L·D·G| at or above this on the coarse grid: refine the grid to follow z^-n
REFINE_ABOVE = 0.8
#: phase step of z^-n allowed in the refined band
PHASE_STEP = math.pi / 8
#: the coarse grid of θ = ωh on (0, π]: log-spaced near DC (slow modes), linear above
COARSE_TH = np.unique(np.concatenate([np.geomspace(1e-7, 0.05, 1500), np.linspace(0.0, math.pi, 1500)[1:]]))
#: the orbit may use this share of the clearance before the verdict warns
CLEARANCE_WARN = 0.8


# ------------------------------------------------------------------------------ blocks
def _tf_at(tf, z: np.ndarray) -> np.ndarray:
    num = np.asarray(tf.num[0][0], dtype=float)
    den = np.asarray(tf.den[0][0], dtype=float)
    return np.polyval(num, z) / np.polyval(den, z)


_loop0_cache: dict = {}


def _on(cg: bool, rc: bool) -> frozenset:
    """The enabled set of :mod:`.loops` for these switches (this module's own frequency model
    has C_g and RC only, so the other switchable blocks of bearing/chain.py stay out)."""
    return frozenset(name for name, on in (("cg", cg), ("rc", rc)) if on)


def _loop0_matrix(v: Mapping[str, Any], cg: bool, delay: int, kg: float) -> np.ndarray:
    """State matrix of the sampled loop without RC (:func:`.loops.sampled_loop`, the kernel's
    blocks). With C_g it is affine in k_g, A₀ + k_g·A₁ (:mod:`.root_locus`), so it is built
    twice per set of the other values and cached: a k_g change costs one small eigvals."""
    key = (cg, delay) + tuple(sorted((k, val) for k, val in v.items()
                                     if k in ("kp", "ki", "kd", "kd_filter_hz", "sensor_gain_V_per_m") + _PLANT_KEYS))
    hit = _loop0_cache.get(key)
    if hit is None:
        l1 = np.asarray(loops.sampled_loop(v, _on(cg, False), delay=delay, kg=1.0).sys.A)
        if cg:
            l2 = np.asarray(loops.sampled_loop(v, _on(cg, False), delay=delay, kg=2.0).sys.A)
            hit = (2 * l1 - l2, l2 - l1)
        else:
            hit = (l1, np.zeros_like(l1))
        if len(_loop0_cache) > 64:
            _loop0_cache.clear()
        _loop0_cache[key] = hit
    return hit[0] + kg * hit[1]


class _Modal:
    """C·(zI − A)⁻¹·B of a small plant at many points, by its eigen-decomposition
    (the ZOH plant's three poles are distinct): O(points), no per-point solve."""

    def __init__(self, a, b, c):
        lam, vec = np.linalg.eig(np.asarray(a, dtype=float))
        self.lam = lam
        self.cv = np.asarray(c, dtype=float) @ vec               # (n_out, n)
        self.wb = np.linalg.solve(vec, np.asarray(b, dtype=float))   # (n, n_in)

    def __call__(self, z: np.ndarray) -> np.ndarray:
        """Shape (n_out, n_pts, n_in)."""
        inv = 1.0 / (z[None, :] - self.lam[:, None])              # (n, n_pts)
        return np.einsum("on,np,ni->opi", self.cv, inv, self.wb)


_PLANT_KEYS = ("mass_kg", "current_stiffness_N_per_A", "position_stiffness_N_per_m", "amp_bandwidth_rad_s",
               "amp_gain_A_per_V", "sample_rate_hz")
_plant_cache: dict = {}


def _plant(v: Mapping[str, Any]):
    """(Ad, Bd, modal response) of the ZOH plant (``bearing.plant.discretize``), cached."""
    key = tuple(float(v[k]) for k in _PLANT_KEYS)
    hit = _plant_cache.get(key)
    if hit is None:
        ad, bd = plant.discretize(v, 1.0 / v["sample_rate_hz"])
        b = np.hstack([bd[:, :1] * v["amp_gain_A_per_V"], bd[:, 1:2]])
        hit = (ad, bd, _Modal(ad, b, [[1, 0, 0], [0, 0, 1]]))
        if len(_plant_cache) > 32:
            _plant_cache.clear()
        _plant_cache[key] = hit
    return hit


def effective_switches(v: Mapping[str, Any]) -> tuple[bool, bool]:
    """(C_g, RC) as the kernel runs them once switched on: with the lift-off logic the RC runs
    only together with C_g (``bearing/kernel.py``; alone its DC integration ramps)."""
    cg = bool(v["enable_cg"])
    rc = bool(v["enable_rc"]) and (cg or not bool(v.get("liftoff_logic", False)))
    return cg, rc


class SampledLoop:
    """Frequency-domain model of the loop as simulated, evaluable at any complex z."""

    def __init__(self, v: Mapping[str, Any], cg: bool | None = None, rc: bool | None = None,
                 kg: float | None = None, krc: float | None = None, speed_hz: float | None = None,
                 delay: int | None = None):
        self.v = v
        cg_eff, rc_eff = effective_switches(v)
        self.cg = cg_eff if cg is None else bool(cg)
        self.rc = rc_eff if rc is None else bool(rc)
        self.kg = float(v["kg"]) if kg is None else float(kg)
        self.krc = float(v["krc"]) if krc is None else float(krc)
        self.speed_hz = float(v["speed_hz"]) if speed_hz is None else float(speed_hz)
        self.delay = int(v["compute_delay_samples"]) if delay is None else int(delay)
        self.dt = 1.0 / v["sample_rate_hz"]
        dt = self.dt
        self.ks = v["sensor_gain_V_per_m"]
        self._ad, self._bd, self._plant = _plant(v)
        self._ct = pid.transfer_function(v["kp"], v["ki"], v["kd"], v["kd_filter_hz"], dt)
        self._cg = integral_feedback.transfer_function(self.kg, dt)
        self._fl = repetitive.lowpass_tf(v["omega_L_rad_s"], dt)
        self._cf = repetitive.lead_tf(v["amp_bandwidth_rad_s"], v["kop"], dt)
        self._coarse_cache = {}
        self.set_speed(self.speed_hz)
        self.filter_poles = np.concatenate([np.roots(self._fl.den[0][0]), np.roots(self._cf.den[0][0])])
        self.poles0 = np.linalg.eigvals(_loop0_matrix(v, self.cg, self.delay, self.kg))
        self.dc_zero = self.rc and (v["ki"] != 0 or (self.cg and self.kg != 0))

    def set_speed(self, speed_hz: float) -> None:
        """Retune the delay line to ``speed_hz`` (eq. 14, as the simulator does); nothing else
        in the loop depends on the speed."""
        self.speed_hz = float(speed_hz)
        self.n_delay = repetitive.delay_samples(self.speed_hz, self.v["omega_L_rad_s"], self.dt)
        self._grid = None

    _coarse_cache: dict

    # -- responses at points z ------------------------------------------------------------
    def static(self, z: np.ndarray) -> dict:
        """The speed-independent blocks at points z (everything but the delay line D)."""
        z = np.asarray(z, dtype=complex)
        p = self._plant(z)
        zd = z ** (-self.delay)
        b = {"px": p[0, :, 0] * zd, "pi": p[1, :, 0] * zd, "pxf": p[0, :, 1], "pif": p[1, :, 1],
             "ct": _tf_at(self._ct, z), "cg": _tf_at(self._cg, z) if self.cg else np.zeros_like(z),
             "fl": _tf_at(self._fl, z), "cf": _tf_at(self._cf, z), "ks": self.ks}
        b["l0"] = b["ks"] * b["ct"] * b["px"] - b["ct"] * b["cg"] * b["pi"]
        b["si"] = b["pi"] / (1.0 + b["l0"])
        b["g"] = 1.0 - self.krc * b["cf"] * b["si"]
        return b

    def delay_line(self, z: np.ndarray) -> np.ndarray:
        """D(z) = ((1−f) + f·z⁻¹)·z⁻ⁿ of the kernel's interpolated delay, evaluated directly."""
        n = math.floor(self.n_delay)
        f = self.n_delay - n
        return ((1.0 - f) + f / z) * z ** (-n)

    def parts(self, z: np.ndarray) -> dict:
        z = np.asarray(z, dtype=complex)
        b = self.static(z)
        b["d"] = self.delay_line(z)
        b["chi"] = 1.0 - b["fl"] * b["d"] * b["g"]
        return b

    def chi(self, z: np.ndarray) -> np.ndarray:
        return self.parts(z)["chi"]

    # -- counting --------------------------------------------------------------------------
    def _coarse(self, r: float) -> tuple[np.ndarray, dict]:
        """The coarse grid θ and the static blocks on |z| = r (cached: a speed change reuses them)."""
        hit = self._coarse_cache.get(r)
        if hit is None:
            hit = (COARSE_TH, self.static(r * np.exp(1j * COARSE_TH)))
            self._coarse_cache[r] = hit
        return hit

    def _extra(self) -> np.ndarray:
        """Refinement of the coarse grid where |F_L·G| ≥ 0.8 (|D| ≤ 1 on the unit circle, so
        |F_L·D·G| < 0.8 elsewhere, Re χ > 0 and the phase cannot wrap there): steps of π/8
        of z⁻ⁿ. The band is narrower for r > 1 (|z⁻ⁿ| < 1); for the slightly smaller r of the
        slow-mode test |z⁻ⁿ| ≤ e^(σ·n·h) ≈ 1.1, inside the threshold's margin."""
        if self._grid is not None:
            return self._grid
        th, b = self._coarse(1.0)
        big = np.abs(b["fl"] * b["g"]) >= REFINE_ABOVE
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
        """(θ, χ(r·e^{jθ})) on the grid, sorted by θ."""
        th_c, bc = self._coarse(r)
        th_e = self._extra()
        be = self.static(r * np.exp(1j * th_e))
        th = np.concatenate([th_c, th_e])
        fl = np.concatenate([bc["fl"], be["fl"]])
        g = np.concatenate([bc["g"], be["g"]])
        chi = 1.0 - fl * self.delay_line(r * np.exp(1j * th)) * g
        order = np.argsort(th, kind="stable")
        return th[order], chi[order]

    def winding(self, r: float = 1.0) -> tuple[int, np.ndarray, np.ndarray]:
        """−(1/2π)·Δarg over the full circle |z| = r of χ (× z/(z−1) on the unit circle when
        the DC zero is structural). Returns (count, θ grid, χ on it)."""
        th, chi = self.chi_on_circle(r)
        z = r * np.exp(1j * th)
        f = chi * z / (z - 1.0) if (self.dc_zero and r == 1.0) else chi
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
        out = self.chi(z)
        for p in self.poles0:
            out = out * (z - p)
        return out

    def locate(self, th: np.ndarray, chi: np.ndarray, r: float, outside: float, k: int = 24,
               extra: np.ndarray | None = None) -> complex | None:
        """Newton (all starts at once) from the grid's deepest minima of |χ| (and ``extra``
        starting points); the converged root of largest |z| beyond ``outside`` (the
        structural DC zero excluded)."""
        a = np.abs(chi)
        loc = np.flatnonzero((a[1:-1] <= a[:-2]) & (a[1:-1] <= a[2:])) + 1
        loc = loc[np.argsort(a[loc])][:k]
        z = r * np.exp(1j * th[loc])
        if extra is not None:
            z = np.concatenate([z, np.asarray(extra, dtype=complex)])
        if z.size == 0:
            return None
        done = np.zeros(z.size, bool)
        failed = np.zeros(z.size, bool)
        with np.errstate(all="ignore"):
            for _ in range(50):
                h = 1e-7 * np.maximum(1.0, np.abs(z))
                f = self._char(np.concatenate([z, z + h]))
                f0, f1 = f[:z.size], f[z.size:]
                dz = f0 * h / (f1 - f0)
                failed |= ~np.isfinite(dz) & ~done
                dz[done | failed] = 0.0
                z = z - dz
                done |= (np.abs(dz) < 1e-12) & ~failed
                if (done | failed).all():
                    break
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
        p, _ = loops.split_dc_mode(p, True)
    return complex(p[int(np.argmax(np.abs(p)))])


def linear_verdict(v: Mapping[str, Any], **override) -> dict:
    """The linear verdict for the loop as simulated at ``v`` (``override``: cg, rc, kg, krc,
    speed_hz, delay). JSON-ready: ``level``, ``reason``, ``unstable_poles``, ``pole``
    (frequency, growth, |z|), ``sensitivity_peak_db``, ``iso_zone``, ``loop``, ``method``."""
    lp = SampledLoop(v, **override)
    dt = lp.dt
    name = ("PID" + (" + C_g" if lp.cg else "") + (" + RC" if lp.rc else "")
            + (", 1-sample delay" if lp.delay else ""))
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
        if lp.rc:
            for r in (1.0005, 1.004, 1.012):   # |z| = e^(growth·h): about 10, 80, 240 1/s at 20 kHz
                th, chi = lp.chi_on_circle(r)
                zr = lp.locate(th, chi, r, 1.0)
                if zr is not None and (z is None or abs(zr) > abs(z)):
                    z = zr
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
    if lp.rc:
        # the slowest mode: starts on circles a little inside the unit circle, and the poles
        # of the loop without RC (RC moves them, it does not create the slow integrator modes)
        z = None
        for sigma in (SLOW_DECAY_PER_S, 20.0, 60.0):
            rr = math.exp(-sigma * dt)
            th, chi = lp.chi_on_circle(rr)
            zr = lp.locate(th, chi, rr, 0.0,
                           extra=1.0001 * lp.poles0[np.abs(lp.poles0) < 1.0] if sigma == 20.0 else None)
            if zr is not None and (z is None or abs(zr) > abs(z)):
                z = zr
    else:
        z = _slowest_eig(lp.poles0, dt, False)
    if z is not None:
        f_hz, growth = _pole_words(z, dt)
        out["pole"] = {"f_hz": f_hz, "growth_per_s": growth, "z_abs": abs(z)}
    # sensitivity peak at u (ISO 14839-3), on the grid of the count
    th = np.unique(np.concatenate([np.geomspace(2 * math.pi * 1.0 * dt, math.pi, 1500),
                                   np.linspace(0.01, math.pi, 500)]))
    b = lp.parts(np.exp(1j * th))
    loop = b["l0"] + (lp.krc * b["cf"] * b["fl"] * b["d"] / (1.0 - b["fl"] * b["d"]) * b["pi"] if lp.rc else 0.0)
    with np.errstate(all="ignore"):
        sens = np.abs(1.0 / (1.0 + loop))
    sens = sens[np.isfinite(sens)]
    peak_db = 20 * math.log10(float(np.max(sens)))
    out["sensitivity_peak_db"], out["iso_zone"] = peak_db, iso_zone(peak_db)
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


def verdict(v: Mapping[str, Any], forecast: bool = True, live: bool = False, **override) -> dict:
    """The one verdict: :func:`linear_verdict` plus the clearance margin (:func:`clearance`)
    and, with ``forecast``, the simulated switch-on transient (:func:`switch_on_forecast`;
    ``live``: as a user's tick while running, else as the scheduled switch-on).

    ``expect`` is what the simulation should do: ``"grows"`` (a pole outside the unit circle),
    ``"touches down"`` (stable, but the steady offset + orbit or the switch-on transient
    reaches the backup bearing), ``"settles"`` otherwise. ``level`` stays the linear one;
    ``warning`` is the text to show before the setting or the switch-on touches down."""
    out = linear_verdict(v, **override)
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

    speeds = np.arange(p.low, p.high + 1e-9, step_hz)
    flags = [ok(s) for s in speeds]
    bands, j = [], 0
    while j < len(speeds):
        if not flags[j]:
            j += 1
            continue
        k = j
        while k + 1 < len(speeds) and flags[k + 1]:
            k += 1
        lo = speeds[j] if j == 0 else _edge(ok, speeds[j - 1], speeds[j], tol_hz)
        hi = speeds[k] if k == len(speeds) - 1 else _edge(ok, speeds[k + 1], speeds[k], tol_hz)
        bands.append([float(lo), float(hi)])
        j = k + 1
    return {"bands_hz": bands, "krc": lp.krc}


def _edge(ok, bad: float, good: float, tol: float) -> float:
    while abs(good - bad) > tol:
        mid = 0.5 * (good + bad)
        if ok(mid):
            good = mid
        else:
            bad = mid
    return float(good)


def kg_range(v: Mapping[str, Any], kg_max: float = 5000.0) -> dict:
    """Stable interval of k_g containing the current one (or the nearest) for the loop as
    switched, by the verdict's count; edges bisected. ``{"range": [lo, hi] | None, "loop"}``."""
    from scipy.optimize import brentq

    def bad(kg: float) -> float:
        return SampledLoop(v, kg=kg).count_outside(1.0) - 0.5

    grid = np.unique(np.concatenate([[1.0], np.linspace(50.0, kg_max, 34), [float(v["kg"])]]))
    vals = np.array([bad(g) for g in grid])
    stable = vals < 0
    lp = SampledLoop(v)
    name = "PID + C_g" + (" + RC" if lp.rc else "")
    if not stable.any():
        return {"range": None, "loop": name}
    j = int(np.searchsorted(grid, float(v["kg"])))
    if not stable[j]:
        idx = np.flatnonzero(stable)
        j = int(idx[np.argmin(np.abs(grid[idx] - float(v["kg"])))])
    lo = j
    while lo > 0 and stable[lo - 1]:
        lo -= 1
    hi = j
    while hi < grid.size - 1 and stable[hi + 1]:
        hi += 1

    def edge(a, b):  # the count is a step function: bisect it
        return float(brentq(bad, grid[a], grid[b], xtol=0.05))

    low = 0.0 if lo == 0 else edge(lo - 1, lo)
    high = float(grid[-1]) if hi == grid.size - 1 else edge(hi, hi + 1)
    return {"range": [low, high], "loop": name}


def full_eigenvalue_count(v: Mapping[str, Any], **override) -> int:
    """Reference for tests: poles outside the unit circle from the full state matrix
    (:func:`.loops.sampled_loop`, DC mode excluded). Cost grows as n³ with the delay line."""
    lp = SampledLoop(v, **override)
    full = loops.sampled_loop(v, _on(lp.cg, lp.rc), delay=lp.delay, kg=lp.kg, krc=lp.krc, speed_hz=lp.speed_hz)
    p = full.poles()
    if lp.rc:
        p, _ = loops.split_dc_mode(p, True)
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
        cx = -lp.ks * b["ct"]
        q = b["fl"] * b["d"] if lp.rc else np.zeros_like(z)
        krc = lp.krc if lp.rc else 0.0
        ctcg = b["ct"] * b["cg"]
        den = (1 - cx * b["px"] - ctcg * b["pi"]) * (1 - q) + krc * b["cf"] * q * b["pi"]
        xr = v[f"runout{h}_um"] * 1e-6 * (-1j) * np.exp(1j * math.radians(v[f"runout{h}_phase_deg"]))
        force = f_unb * np.exp(1j * chi_unb) if h == 1 else 0.0
        num = cx * xr * (1 - q) + (cx * b["pxf"] * (1 - q) + (ctcg * (1 - q) - krc * b["cf"] * q) * b["pif"]) * force
        x = b["px"] * num / den + b["pxf"] * force
        out.append({"harmonic": h, "f_hz": h * lp.speed_hz, "radius_um": float(abs(x[0]) * 1e6)})
    return out


def steady_offset_um(v: Mapping[str, Any], cg: bool, rc: bool) -> float:
    """Radial steady offset: with C_g (or RC) the DC current goes to zero and the rotor sits
    where the permanent magnets carry gravity, on both axes (gravity at 45°): √2·G/(2·k_x)·√2/2…
    i.e. √2 × the per-axis zero-power offset; with the PID integrator alone it is centred."""
    if cg or rc:
        return math.sqrt(2.0) * plant.zero_power_offset_um(v)
    return 0.0


def clearance(v: Mapping[str, Any], **override) -> dict:
    """How much of the backup-bearing clearance the steady offset plus the predicted orbit uses
    (radially): ``{"offset_um", "orbit_um", "total_um", "clearance_um", "used_pct", "warn",
    "text"}``. The orbit is the sum of the harmonic radii (an upper bound of its extent)."""
    lp = SampledLoop(v, **override)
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
    how = "ticking" if live else "the scheduled switch-on of"
    text = f"{how} {parts} from the PID-only state peaks at {r[j]:.0f} µm, {tr['t_s'][j]:.2f} s after"
    if touched:
        text += " — **it touches down**"
    elif r[j] >= CLEARANCE_WARN * c:
        text += f" ({100 * r[j] / c:.0f} % of the clearance)"
    return {"peak_um": float(r[j]), "peak_t_s": float(tr["t_s"][j]), "touchdown": touched,
            "clearance_um": c, "text": text}
