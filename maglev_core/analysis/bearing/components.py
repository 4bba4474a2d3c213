"""Responses of the bearing loop's blocks on one set of points, and what the loop makes of them.

:class:`Components` holds each block's response (plant x/u and i/u, PID C_t, C_g, F_L, C_f, the
repetitive delay D and the series blocks on u such as the notch) and folds them into the loop
gain at u, the current sensitivity S_i and the repetitive loop's characteristic function χ
(the formulas are in :mod:`.frequency`'s docstring). :mod:`.frequency` fills it on a frequency
grid with python-control's systems (``maglev analyze``); :func:`sampled_at` fills it at any
complex points z (circles |z| = r for the verdict's argument-principle counts) from each
block's numpy polynomials (``Block.sampled_poly`` in bearing/chain.py) and the plant's modal
form — pure numpy, so the verdict that every scenario runs needs no python-control.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from ...bearing import chain, plant, repetitive


def series_blocks():
    """Controller blocks in series on u after the PID (their product multiplies the loop gain)."""
    return [b for b in chain.CONTROLLER if b.signal == ("u", "u") and b.combine == "series"]


@dataclass
class Components:
    """Responses of every block on one frequency grid ``w`` (rad/s)."""

    w: np.ndarray
    px: np.ndarray       # x/u, m/V
    pi: np.ndarray       # i/u, A/V
    ct: np.ndarray       # PID
    cg: np.ndarray       # C_g (k_g/s or its sampled form)
    fl: np.ndarray       # F_L
    cf: np.ndarray       # C_f
    d: np.ndarray        # delay of the repetitive loop
    ks: float
    sampled: bool
    dt: float = 0.0      # sample period (0: continuous)
    post: dict = field(default_factory=dict)   # block name -> response of a series block on u
    pxf: np.ndarray | None = None   # x/F, m/N (the force input: unbalance; :func:`sampled_at` only)
    pif: np.ndarray | None = None   # i/F, A/N

    def series(self, enabled: frozenset) -> np.ndarray | None:
        """Product of the enabled series blocks on u (None when there are none)."""
        out = None
        for name, r in self.post.items():
            if name in enabled:
                out = r if out is None else out * r
        return out

    def l0(self, enabled: frozenset) -> np.ndarray:
        """Loop gain at u without repetitive control."""
        out = self.ks * self.ct * self.px
        if "cg" in enabled:
            out = out - self.ct * self.cg * self.pi
        n = self.series(enabled)
        return out if n is None else n * out

    def si(self, enabled: frozenset) -> np.ndarray:
        """S_i = P_i/(1 + L0): current per volt injected at the amplifier input."""
        return self.pi / (1.0 + self.l0(enabled))

    def internal_model(self) -> np.ndarray:
        fd = self.fl * self.d
        return fd / (1.0 - fd)

    def rc_path(self, enabled: frozenset, krc: float) -> np.ndarray:
        """k_rc·N·C_f (N: the series blocks on u): the repetitive path's gain after R."""
        n = self.series(enabled)
        return krc * self.cf if n is None else krc * n * self.cf

    def loop(self, enabled: frozenset, krc: float) -> np.ndarray:
        """Full loop gain L at u."""
        out = self.l0(enabled)
        if "rc" in enabled:
            out = out + self.rc_path(enabled, krc) * self.internal_model() * self.pi
        return out

    def rc_return(self, enabled: frozenset, krc: float) -> np.ndarray:
        """k_rc·N·C_f·S_i: what the repetitive path gets back through the rest of the loop."""
        return self.rc_path(enabled, krc) * self.si(enabled)

    def rc_characteristic(self, enabled: frozenset, krc: float) -> np.ndarray:
        """χ = 1 − F_L·D·(1 − k_rc·N·C_f·S_i): its zeros are the poles of the repetitive loop."""
        return 1.0 - self.fl * self.d * (1.0 - self.rc_return(enabled, krc))




# ------------------------------------------------------------------------------ numpy, any z
class _Modal:
    """C·(zI − A)⁻¹·B of the small ZOH plant at many points, by its eigen-decomposition (its
    three poles are distinct): O(points), no per-point solve."""

    def __init__(self, a, b, c):
        lam, vec = np.linalg.eig(np.asarray(a, dtype=float))
        self.lam = lam
        self.cv = np.asarray(c, dtype=float) @ vec                     # (n_out, n)
        self.wb = np.linalg.solve(vec, np.asarray(b, dtype=float))     # (n, n_in)

    def __call__(self, z: np.ndarray) -> np.ndarray:
        """Shape (n_out, n_pts, n_in)."""
        inv = 1.0 / (z[None, :] - self.lam[:, None])
        return np.einsum("on,np,ni->opi", self.cv, inv, self.wb)


_PLANT_KEYS = ("mass_kg", "current_stiffness_N_per_A", "position_stiffness_N_per_m", "amp_bandwidth_rad_s",
               "amp_gain_A_per_V", "sample_rate_hz")
_cache: dict = {}
_CACHE_MAX = 256


def _cached(key, make):
    hit = _cache.get(key)
    if hit is None:
        if len(_cache) >= _CACHE_MAX:
            _cache.clear()
        hit = _cache[key] = make()
    return hit


def zoh_plant(v: Mapping[str, Any]):
    """(Ad, Bd, modal response of [x, i] to [u, F]) of the ZOH plant (``plant.discretize``), cached."""
    key = ("plant",) + tuple(float(v[k]) for k in _PLANT_KEYS)

    def make():
        ad, bd = plant.discretize(v, 1.0 / v["sample_rate_hz"])
        b = np.hstack([bd[:, :1] * v["amp_gain_A_per_V"], bd[:, 1:2]])
        return ad, bd, _Modal(ad, b, [[1, 0, 0], [0, 0, 1]])

    return _cached(key, make)


def _horner(c: tuple, z: np.ndarray) -> np.ndarray:
    if len(c) == 1:
        return np.full(z.shape, complex(c[0]))
    out = c[0] * z + c[1]
    for a in c[2:]:
        out = out * z + a
    return out


def _block_key(b, v) -> tuple:
    return (b.name,) + tuple(v[p] for p in b.params) + (v["sample_rate_hz"],)


class Laws:
    """The sampled laws of every block of the loop at values ``v`` (numpy coefficients, the
    plant in modal form), evaluable at any points z as :class:`Components`."""

    def __init__(self, v: Mapping[str, Any], delay: int):
        self.v, self.delay = v, int(delay)
        dt = self.dt = 1.0 / v["sample_rate_hz"]
        _, _, modal = zoh_plant(v)
        self.lam = modal.lam
        self.cw = modal.cv[:, :, None] * modal.wb[None, :, :]        # (out, mode, in)
        self.plant_key = ("plant", self.delay) + tuple(float(v[k]) for k in _PLANT_KEYS)
        blocks = {b.name: b for b in chain.CONTROLLER}
        self.laws = {}      # name -> (cache key, num, den)
        for name in ("pid", "cg"):
            self.laws[name] = (_block_key(blocks[name], v),) + tuple(
                tuple(float(c) for c in p) for p in blocks[name].sampled_poly(v, dt))
        self.laws["fl"] = (("fl", v["omega_L_rad_s"], dt),) + repetitive.lowpass_polys(v["omega_L_rad_s"], dt)
        self.laws["cf"] = (("cf", v["amp_bandwidth_rad_s"], v["kop"], dt),) + repetitive.lead_polys(
            v["amp_bandwidth_rad_s"], v["kop"], dt)
        self.post = [b.name for b in series_blocks()]
        for b in series_blocks():
            self.laws[b.name] = (_block_key(b, v),) + tuple(tuple(float(c) for c in p) for p in b.sampled_poly(v, dt))

    def _law(self, name: str, z: np.ndarray, grid_key) -> np.ndarray:
        key, num, den = self.laws[name]
        if grid_key is None:
            return _horner(num, z) / _horner(den, z)
        return _cached((grid_key,) + key, lambda: _horner(num, z) / _horner(den, z))

    def _plant(self, z: np.ndarray) -> tuple:
        inv = 1.0 / (z[None, :] - self.lam[:, None])                     # (mode, pts)
        p = np.einsum("omi,mp->oip", self.cw, inv)                       # (out, in, pts)
        zd = z ** (-self.delay) if self.delay else 1.0
        return p[0, 0] * zd, p[1, 0] * zd, p[0, 1], p[1, 1]

    def at(self, z: np.ndarray, grid_key: Any = None) -> Components:
        """Every block's response at the points ``z`` (the delay D left at 1: the caller
        evaluates z^−N itself). With ``grid_key`` (a name for these points, e.g. a fixed grid
        on one circle) each block's response is cached under its own parameter values, so a
        change of one gain recomputes one block only."""
        z = np.asarray(z, dtype=complex)
        if grid_key is None:
            px, pi, pxf, pif = self._plant(z)
        else:
            px, pi, pxf, pif = _cached((grid_key,) + self.plant_key, lambda: self._plant(z))
        post = {name: self._law(name, z, grid_key) for name in self.post}
        return Components(None, px, pi, self._law("pid", z, grid_key), self._law("cg", z, grid_key),
                          self._law("fl", z, grid_key), self._law("cf", z, grid_key), 1.0,
                          self.v["sensor_gain_V_per_m"], True, self.dt, post=post, pxf=pxf, pif=pif)


def sampled_at(v: Mapping[str, Any], z: np.ndarray, delay: int, grid_key: Any = None) -> Components:
    """:meth:`Laws.at` of the laws at ``v``."""
    return Laws(v, delay).at(z, grid_key)


def delay_line(n_delay: float, z: np.ndarray, r: float | None = None, th: np.ndarray | None = None) -> np.ndarray:
    """D(z) = ((1−f) + f·z⁻¹)·z⁻ⁿ of the kernel's interpolated delay line, n = ⌊N⌋, evaluated
    directly (its cost does not grow with N); on a circle z = r·e^{jθ} give ``r`` and ``th``
    (z⁻ⁿ = r⁻ⁿ·e^{−jnθ}, no complex power)."""
    n = math.floor(n_delay)
    f = n_delay - n
    zn = r ** (-n) * np.exp(-1j * n * th) if th is not None else z ** (-n)
    return ((1.0 - f) + f / z) * zn
