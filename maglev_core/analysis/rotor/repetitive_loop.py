"""Stability of the whole-rotor loop with the repetitive controller, without its delay line.

Each of the four channels runs the bearing's plug-in repetitive controller (Xu 2017 Fig. 5,
eq. 9-14): p = F_L·D·(p − i_c), u_c += k_rc·N·C_f·p (N: the series blocks on u, e.g. the notch,
when the rotor kernel runs them). D(z) = ((1−f) + f·z⁻¹)·z⁻ⁿ is the interpolated delay line of
≈ f_s/Ω samples — about 100 to 2000 states per channel, 436 in all at 200 Hz. It is never put
into a matrix. With S(z) the 4×4 transfer from a voltage added to the channels' u to the four
coil currents through the loop *without* RC (``closed_loop.build(rc=False)``, every other block
as switched), the closed loop's characteristic polynomial factors exactly as

    Δ(z) = Δ₀(z) · [den F_L · den C_f · z^(n+1)]⁴ · det χ(z),   χ = I − F_L·D·(I − k_rc·N·C_f·S)

(the MIMO form of the bearing's identity, ``analysis/bearing/verdict.py``: the four internal
models are equal scalars times I). So, by the argument principle, the number of closed-loop
poles outside the unit circle is

    #{eig A₀ : |z| > 1} + 4·#{poles of F_L, C_f : |z| > 1} − (1/2π)·Δ arg det χ(e^{jθ}),

θ over the whole circle (twice (0, π], conjugate symmetry; det χ → 1 as z → ∞). S comes from
the eigen-decomposition of the balanced A₀ (the same one the Campbell modes use), checked against
a direct solve at one point (a direct batched solve is the fallback). The phase of det χ
cannot wrap where |F_L|·ρ(N·(I − k_rc·C_f·S)) < :data:`REFINE_ABOVE` (each of the four factors
1 − F_L·D·μ_k then stays within ±asin(0.35) of 0, so Re det χ > 0); only there is the
bearing's coarse grid refined to follow z⁻ⁿ by π/8 per step. On the circle det χ has the
structural DC zero of order 4 (F_L(1) = D(1) = 1 and S(1) = 0 with an integrator), removed by
(z/(z−1))⁴: one constant mode per channel (the DC split between C_g and the RC).

The modes themselves (shape, whirl, damping) are those of the loop without RC; an RC-loop pole
outside the circle is located by Newton's method on det χ from the grid's minima of |det χ|,
and its shape read from χ's null vector pushed through the loop. The reference is the dense
eigenvalue problem of the full loop (:func:`dense_max_abs_z`, seconds per speed), used by tests.
Written by hand because no library counts the zeros of a 4×4 matrix function with a
fractional delay; numpy does the linear algebra.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
from scipy.linalg import matrix_balance

from ...bearing import chain, repetitive
from ..bearing.components import Laws, delay_line, series_blocks
from ..bearing.verdict import PHASE_STEP
from ..common import newton_step
from . import closed_loop

#: the coarse grid of θ = ωh on (0, π]: log-spaced near DC (the slow modes), linear above (every
#: rotor mode has ζ·f wider than its spacing; a steeper phase turn is subdivided, MAX_TURN)
COARSE_TH = np.unique(np.concatenate([np.geomspace(1e-7, 0.05, 400), np.linspace(0.0, math.pi, 800)[1:]]))
#: refine the grid where |F_L|·ρ(N·(I − k_rc·C_f·S)) reaches this: below it no factor of det χ can wrap
REFINE_ABOVE = 0.35
#: the modal S(z) is used when it matches a direct solve at a test point to this relative error
MODAL_TOL = 1e-7
#: Newton steps per start, and the step below which a start has converged (Newton converges only
#: linearly on the double zeros the x/y symmetry gives at Ω = 0: 40 steps halve 1e-4 below 1e-10)
NEWTON_STEPS = 40
NEWTON_TOL = 1e-10
#: around every point where F_L·D = 1 (the internal model's poles, beside each harmonic) the
#: grid gets this many points per side, geometrically spaced from HARMONIC_INNER up to the
#: grid's spacing: det χ's zeros there sit at a distance and angle offset of the same order
#: (≈ |1 − μ|/N for an eigenvalue μ of G near 1), which such a grid resolves at every scale
HARMONIC_POINTS = 20
HARMONIC_INNER = 1e-9
#: ... where the first-order distance of a zero from the circle is below this many grid spacings
CLUSTER_BELOW = 1.0
#: Newton starts for :meth:`RCLoop.locate`: the deepest minima of |det χ|
LOCATE_STARTS = 24
#: Newton starts for :meth:`RCLoop.quick_pole`: the first-order zeros farthest outside
QUICK_STARTS = 8
#: Newton starts at these radii beside the grid's minima (growth ≈ 6, 20, 60 1/s at 20 kHz)
START_RADII = (1.0003, 1.001, 1.003)
#: neighbours on the grid may differ by at most this phase of det χ (else the interval is subdivided)
MAX_TURN = math.pi / 3
#: points per subdivided interval, and the most subdivisions
SUBDIVIDE = 8
MAX_LEVELS = 10


@dataclass
class Modal:
    """Eigen-decomposition of the balanced state matrix of the loop without RC: its poles,
    eigenvectors (of the unbalanced matrix) and S(z) = C_i·(zI − A₀)⁻¹·B_u in modal form."""

    poles: np.ndarray
    vectors: np.ndarray
    cv: np.ndarray | None = None     # C_i·T·W (4, n)
    wb: np.ndarray | None = None     # W⁻¹·T⁻¹·B_u (n, 4)
    a: np.ndarray | None = None
    b_u: np.ndarray | None = None
    direct: bool = False             # the modal form failed its check: solve per point
    w: np.ndarray | None = None      # eigenvectors of the balanced matrix
    scale: np.ndarray | None = None  # the balancing's diagonal scaling

    def s(self, z: np.ndarray) -> np.ndarray:
        """S at the points z: shape (points, 4 currents, 4 inputs)."""
        z = np.asarray(z, dtype=complex)
        if self.cv is None and not self.direct:
            self._prepare()
        if self.direct:
            n = self.a.shape[0]
            m = z[:, None, None] * np.eye(n)[None] - self.a[None]
            x = np.linalg.solve(m, np.broadcast_to(self.b_u.astype(complex), (z.size, n, 4)))
            return x[:, 8:12, :]
        inv = 1.0 / (z[:, None] - self.poles[None, :])                  # (points, n)
        left = (inv[:, None, :] * self.cv[None]).reshape(4 * z.size, -1)  # one GEMM for all points
        return (left @ self.wb).reshape(z.size, 4, 4)


    def _prepare(self) -> None:
        """S's modal form, checked against a direct solve at one point (else solve per point)."""
        try:
            self.cv = self.vectors[8:12, :]
            self.wb = np.linalg.solve(self.w, self.b_u / self.scale[:, None])
            z0 = np.array([np.exp(0.3j)])
            ref = Modal(self.poles, self.vectors, a=self.a, b_u=self.b_u, direct=True).s(z0)
            err = np.max(np.abs(self.s(z0) - ref)) / max(np.max(np.abs(ref)), 1e-300)
            self.direct = not (err < MODAL_TOL)
        except np.linalg.LinAlgError:
            self.direct = True


def modal(loop: closed_loop.RotorLoop) -> Modal:
    """Balanced eigen-decomposition of the loop without RC (S's modal form built when first used)."""
    ab, (t, _) = matrix_balance(loop.a, permute=False, separate=True)
    lam, w = np.linalg.eig(ab)
    vec = t[:, None] * w                        # eigenvectors of A (t is the diagonal scaling)
    return Modal(lam, vec, a=loop.a, b_u=loop.b_u, w=w, scale=t)


class RCLoop:
    """The rotor loop at one speed with every block as switched and the RC on: det χ on the unit
    circle, the count of poles outside it, the fastest-growing one."""

    def __init__(self, v: Mapping[str, Any], speed_hz: float, loop: closed_loop.RotorLoop,
                 m: Modal | None = None):
        self.v = v
        self.speed_hz = float(speed_hz)
        self.loop = loop
        self.modal = modal(loop) if m is None else m
        self.dt = loop.dt
        self.krc = float(v["krc"])
        # the delay as the kernel tunes it (eq. 14 for the sampled loop; at least the buffer's speed)
        self.n_delay = repetitive.delay_samples(max(self.speed_hz, repetitive.MIN_SPEED_HZ),
                                                v["omega_L_rad_s"], self.dt)
        self.delay = int(v["compute_delay_samples"])
        self.laws = Laws(v, self.delay)
        self.enabled = chain.enabled(v, on=("rc",), off=() if closed_loop.notch_on(v) else ("notch",))
        self.series = [b.name for b in series_blocks() if b.name in self.enabled]
        self.filter_poles = np.array([-d[1] / d[0] for d in (
            repetitive.lowpass_polys(v["omega_L_rad_s"], self.dt)[1],
            repetitive.lead_polys(v["amp_bandwidth_rad_s"], v["kop"], self.dt)[1])])
        self.dc_zero = v["ki"] != 0 or (bool(v["enable_cg"]) and v["kg"] != 0)
        self._cached: tuple | None = None
        self._starts = np.zeros(0, complex)
        self._coarse_hit: tuple | None = None

    # -- χ ----------------------------------------------------------------------------------
    def _blocks(self, z: np.ndarray, key: Any) -> tuple[np.ndarray, np.ndarray]:
        """(F_L, G = I − k_rc·N·C_f·S) at the points z (``key``: cache name of a fixed grid)."""
        comp = self.laws.at(z, key)
        path = self.krc * comp.cf
        for name in self.series:
            path = path * comp.post[name]
        g = np.eye(4)[None] - path[:, None, None] * self.modal.s(z)
        return comp.fl, g

    def chi(self, z: np.ndarray) -> np.ndarray:
        """χ(z) = I − F_L·D·G(z), shape (points, 4, 4)."""
        z = np.atleast_1d(np.asarray(z, dtype=complex))
        fl, g = self._blocks(z, None)
        return np.eye(4)[None] - (fl * delay_line(self.n_delay, z))[:, None, None] * g

    def _coarse(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(θ, F_L, G, refine?) on the coarse grid, and the refinement points following z⁻ⁿ where
        |F_L|·ρ(G) reaches REFINE_ABOVE (ρ(G) ≤ its largest row sum of |G_ij|, an induced norm)."""
        if self._coarse_hit is None:
            th_c = COARSE_TH
            fl_c, g_c = self._blocks(np.exp(1j * th_c), ("rotor-rc-coarse",))
            big = np.abs(fl_c) * np.max(np.sum(np.abs(g_c), axis=2), axis=1) >= REFINE_ABOVE
            self._coarse_hit = (th_c, fl_c, g_c, big, self._band_points(th_c, big))
        return self._coarse_hit

    def _band_points(self, th_c: np.ndarray, big: np.ndarray) -> np.ndarray:
        """Points inside the coarse intervals next to a flagged point, π/8 of z⁻ⁿ apart."""
        step = PHASE_STEP / (self.n_delay + self.delay + 2)
        gap = np.diff(th_c)
        idx = np.flatnonzero((big[:-1] | big[1:]) & (gap > step))
        if idx.size == 0:
            return np.zeros(0)
        m = np.ceil(gap[idx] / step).astype(int)           # sub-intervals per refined interval
        owner = np.repeat(np.arange(idx.size), m - 1)
        k = np.arange(owner.size) - np.repeat(np.cumsum(m - 1) - (m - 1), m - 1) + 1
        return th_c[idx][owner] + gap[idx][owner] * k / m[owner]

    def _crossings(self, th: np.ndarray, fd: np.ndarray, big: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(θ₀, grid spacing there) where F_L·D passes the positive real axis (|·| arbitrary) in
        the refined band: beside each internal-model pole."""
        ph = np.unwrap(np.angle(fd))
        turns = np.floor(ph / (2 * math.pi))
        cross = np.flatnonzero((turns[1:] != turns[:-1]) & (big[1:] | big[:-1]))
        lev = 2 * math.pi * np.maximum(turns[cross], turns[cross + 1])
        with np.errstate(all="ignore"):
            w = np.clip((lev - ph[cross]) / (ph[cross + 1] - ph[cross]), 0.0, 1.0)
        gap = th[cross + 1] - th[cross]
        return th[cross] + w * gap, gap

    def _first_order(self, th0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(|F_L·D|·μ_k, first-order zeros e^{jθ₀}·(|F_L·D|·μ_k)^{1/N'}) at the crossings θ₀."""
        z0 = np.exp(1j * th0)
        fl, g = self._blocks(z0, None)
        hk = np.abs(fl * delay_line(self.n_delay, z0, 1.0, th0))[:, None] * np.linalg.eigvals(g)
        with np.errstate(all="ignore"):
            est = z0[:, None] * hk ** (1.0 / (self.n_delay + self.delay + 1.0))
        return hk, est

    def quick_pole(self) -> complex | None:
        """A closed-loop pole outside the unit circle found without the count: Newton's method on
        det χ from the first-order zeros beside the internal-model poles that lie outside. The
        grid follows only F_L·D (no S) up to where |F_L| falls below REFINE_ABOVE; S is evaluated
        at the crossings only. None when none converges outside — then only
        :meth:`count_outside` can say the loop is stable (a crossing missed here costs time, not
        correctness)."""
        num, den = repetitive.lowpass_polys(self.v["omega_L_rad_s"], self.dt)
        th_c = COARSE_TH
        fl_c = np.polyval(num, np.exp(1j * th_c)) / np.polyval(den, np.exp(1j * th_c))
        big = np.abs(fl_c) >= REFINE_ABOVE
        th_e = self._band_points(th_c, big)
        th = np.concatenate([th_c, th_e])
        z = np.exp(1j * th)
        fl = np.polyval(num, z) / np.polyval(den, z)
        order = np.argsort(th, kind="stable")
        th, fl = th[order], fl[order]
        th0, _ = self._crossings(th, fl * delay_line(self.n_delay, z[order], 1.0, th),
                                 np.abs(fl) >= REFINE_ABOVE)
        if th0.size == 0:
            return None
        _, est = self._first_order(th0)
        est = est.ravel()
        est = est[np.abs(est) > 1.0 - 1e-5]
        if est.size == 0:
            return None
        roots = self._newton(est[np.argsort(-np.abs(est))][:QUICK_STARTS].copy())
        out = roots[np.abs(roots) > 1.0 + 1e-9] if roots.size else roots
        return complex(out[int(np.argmax(np.abs(out)))]) if out.size else None

    def _grid(self) -> tuple[np.ndarray, np.ndarray]:
        """(θ, det χ) on (0, π]: the coarse grid plus the refinement, sorted."""
        if self._cached is not None:
            return self._cached
        th_c, fl_c, g_c, big, th_e = self._coarse()
        if th_e.size:
            fl_e, g_e = self._blocks(np.exp(1j * th_e), None)
            th = np.concatenate([th_c, th_e])
            fl = np.concatenate([fl_c, fl_e])
            g = np.concatenate([g_c, g_e])
        else:
            th, fl, g = th_c, fl_c, g_c
        order = np.argsort(th, kind="stable")
        th, fl, g = th[order], fl[order], g[order]
        fd = fl * delay_line(self.n_delay, np.exp(1j * th), 1.0, th)
        det = np.linalg.det(np.eye(4)[None] - fd[:, None, None] * g)
        # where F_L·D passes 1 inside the refined band: the internal model's poles. To first order
        # det χ's zeros there are z ≈ e^{jθ₀}·(|F_L·D|·μ_k)^{1/N'} (μ_k: eigenvalues of G), at a
        # distance ≈ |1 − |F_L·D|·μ_k|/N' from the circle; where that is below a few grid spacings,
        # a geometric cluster of points on both sides resolves the phase turn at every scale
        big_all = np.abs(fl) * np.max(np.sum(np.abs(g), axis=2), axis=1) >= REFINE_ABOVE
        th0, gap = self._crossings(th, fd, big_all)
        starts = np.zeros(0, complex)
        if th0.size:
            n_eff = self.n_delay + self.delay + 1.0
            hk, est = self._first_order(th0)
            starts = est.ravel()
            need = np.min(np.abs(1.0 - hk), axis=1) / n_eff < CLUSTER_BELOW * gap
            off = np.geomspace(HARMONIC_INNER, 1.0, HARMONIC_POINTS)
            th_h = (th0[need, None] + np.concatenate([-off, off])[None, :] * 2.0 * gap[need, None]).ravel()
            th_h = th_h[(th_h > th[0]) & (th_h < math.pi)]
            if th_h.size:
                th = np.concatenate([th, th_h])
                det = np.concatenate([det, self._det(np.exp(1j * th_h))])
                order = np.argsort(th, kind="stable")
                th, det = th[order], det[order]
        self._starts = starts
        # where det χ still turns by more than MAX_TURN between neighbours (a zero of one factor
        # close to the circle), subdivide those intervals until it does not
        for _ in range(MAX_LEVELS):
            d = np.angle(det[1:] / det[:-1])
            bad = np.flatnonzero(np.abs(d) > MAX_TURN)
            if bad.size == 0:
                break
            t = np.linspace(0.0, 1.0, SUBDIVIDE + 1)[1:-1]
            th_n = (th[bad, None] + (th[bad + 1] - th[bad])[:, None] * t[None, :]).ravel()
            th = np.concatenate([th, th_n])
            det = np.concatenate([det, self._det(np.exp(1j * th_n))])
            order = np.argsort(th, kind="stable")
            th, det = th[order], det[order]
        self._cached = (th, det)
        return self._cached

    def _dc_free(self, th: np.ndarray, det: np.ndarray) -> np.ndarray:
        if not self.dc_zero:
            return det
        z = np.exp(1j * th)
        return det * (z / (z - 1.0)) ** 4

    def _newton(self, z: np.ndarray) -> np.ndarray:
        """Newton's method on det χ from every start at once; the converged distinct zeros
        (the structural DC zero excluded), Im z ≥ 0."""
        done = np.zeros(z.size, bool)
        with np.errstate(all="ignore"):
            for _ in range(NEWTON_STEPS):
                act = np.flatnonzero(~done)
                if act.size == 0:
                    break
                za = z[act]
                dz = newton_step(self._det, za)
                dz[~np.isfinite(dz)] = np.nan
                z[act] = za - dz
                done[act[np.abs(dz) < NEWTON_TOL]] = True
        ok = done & np.isfinite(z) & (np.abs(z - 1.0) > 1e-6) & (np.abs(z) < 3.0) & (np.abs(z) > 1e-3)
        roots: list[complex] = []
        for r in z[ok]:
            r = complex(r.real, abs(r.imag))
            if all(abs(r - q) > 1e-8 for q in roots):
                roots.append(r)
        return np.array(roots, dtype=complex)

    def winding(self) -> int:
        """−(1/2π)·Δarg det χ over the unit circle (the structural DC zero removed)."""
        th, det = self._grid()
        ph = np.unwrap(np.angle(self._dc_free(th, det)))
        return int(round(-(ph[-1] - ph[0]) / math.pi))

    def count_outside(self) -> int:
        """Closed-loop poles with |z| > 1 (the four DC modes excluded)."""
        n0 = int(np.sum(np.abs(self.modal.poles) > 1.0))
        nf = int(np.sum(np.abs(self.filter_poles) > 1.0))
        return n0 + 4 * nf + self.winding()

    # -- the pole ---------------------------------------------------------------------------
    def _det(self, z: np.ndarray) -> np.ndarray:
        return np.linalg.det(self.chi(z))

    def locate(self) -> complex | None:
        """The RC-loop pole of largest |z| > 1 that Newton's method reaches from the grid's
        deepest minima of |det χ|, started just outside the circle (None when none converges
        outside)."""
        th, det = self._grid()
        a = np.abs(self._dc_free(th, det))
        loc = np.flatnonzero((a[1:-1] <= a[:-2]) & (a[1:-1] <= a[2:])) + 1
        loc = loc[np.argsort(a[loc])][:LOCATE_STARTS]
        first = self._starts[np.abs(self._starts) > 1.0 - 1e-4]     # first-order zeros outside (or about)
        first = first[np.argsort(-np.abs(first))][:LOCATE_STARTS]
        roots = self._newton(first.copy()) if first.size else first
        if not np.any(np.abs(roots) > 1.0):
            roots = self._newton(np.concatenate([r * np.exp(1j * th[loc]) for r in START_RADII]))
        out = roots[np.abs(roots) > 1.0]
        if out.size == 0:
            return None
        return complex(out[int(np.argmax(np.abs(out)))])

    def shape_vector(self, z: complex) -> np.ndarray:
        """The plant states [q, q̇, i] of the RC-loop mode at pole z: χ's null vector p (the four
        internal-model outputs) injected as k_rc·N·C_f·p and pushed through (zI − A₀)⁻¹·B_u."""
        zz = np.array([z])
        chi = self.chi(zz)[0]
        _, _, vh = np.linalg.svd(chi)
        p = vh[-1].conj()
        comp = self.laws.at(zz)
        path = self.krc * comp.cf[0]
        for name in self.series:
            path = path * comp.post[name][0]
        n = self.loop.a.shape[0]
        x = np.linalg.solve(z * np.eye(n) - self.loop.a, self.loop.b_u @ (path * p))
        return x[:self.loop.n_plant]


def dense_max_abs_z(v: Mapping[str, Any], speed_hz: float, cross: bool | None = None) -> float:
    """Reference: largest |z| of the full sampled loop with RC (its delay lines as states, dense
    ``eig``), the four structural DC modes removed. Seconds per speed; for tests."""
    z = np.linalg.eigvals(closed_loop.build(v, speed_hz, rc=True, cross=cross).a)
    z = z[np.argsort(np.abs(z - 1.0))][4:]
    return float(np.max(np.abs(z)))
