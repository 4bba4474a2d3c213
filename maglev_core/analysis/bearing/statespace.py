"""The sampled loop without repetitive control as a numpy state matrix, folded over the chain.

The verdict (:mod:`.verdict`) needs the closed-loop poles of the loop without RC (≤ 12
states: plant 3, computation delay 0–1, PID 2, C_g 1, notch 2) at every call, and it runs
inside every bearing scenario (a sweep point). python-control builds the same matrix
(:func:`.loops.sampled_loop`, the reference in tests/test_verdict_chain.py) but costs ~4 s to
import and milliseconds per build, more than the whole verdict may cost; what the verdict
needs is four operations on tiny matrices, so they are hand-written here:

* :class:`SS` — (A, B, C, D) with ``a + b`` (parallel, same inputs) and ``a * b`` (series, b
  first), the algebra :func:`maglev_core.bearing.chain.fold` folds in;
* :func:`from_polys` — controllable canonical realisation of a block's ``sampled_poly``;
* :func:`closed_loop_matrix` — plant (``bearing.plant.discretize``, with the delay) in
  positive feedback with the folded controller, as ``control.feedback(p, k, sign=1)`` does.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from ...bearing import chain


@dataclass(frozen=True)
class SS:
    """A discrete linear system x⁺ = A·x + B·u, y = C·x + D·u (numpy arrays)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray

    @property
    def n(self) -> int:
        return self.a.shape[0]

    def __add__(self, o: "SS") -> "SS":
        """Parallel sum: the same inputs, outputs added."""
        n, m = self.n, o.n
        a = np.zeros((n + m, n + m))
        a[:n, :n], a[n:, n:] = self.a, o.a
        return SS(a, np.vstack([self.b, o.b]), np.hstack([self.c, o.c]), self.d + o.d)

    def __mul__(self, o: "SS") -> "SS":
        """Series connection: ``o`` first, then ``self`` (as python-control's ``self * o``)."""
        n, m = o.n, self.n
        a = np.zeros((n + m, n + m))
        a[:n, :n] = o.a
        a[n:, :n] = self.b @ o.c
        a[n:, n:] = self.a
        return SS(a, np.vstack([o.b, self.b @ o.d]), np.hstack([self.d @ o.c, self.c]), self.d @ o.d)


def gain(k: float) -> SS:
    return SS(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[float(k)]]))


def stack(systems: list[SS]) -> SS:
    """The MISO system y = Σ_j systems_j(u_j) (block-diagonal states, side-by-side inputs)."""
    n = sum(s.n for s in systems)
    a = np.zeros((n, n))
    b = np.zeros((n, len(systems)))
    c = np.zeros((1, n))
    d = np.zeros((1, len(systems)))
    o = 0
    for j, s in enumerate(systems):
        k = s.n
        a[o:o + k, o:o + k] = s.a
        b[o:o + k, j] = s.b[:, 0]
        c[0, o:o + k] = s.c[0]
        d[0, j] = s.d[0, 0]
        o += k
    return SS(a, b, c, d)


def from_polys(num, den) -> SS:
    """Controllable canonical realisation of the proper num(z)/den(z) (highest power first)."""
    den = np.trim_zeros(np.asarray(den, dtype=float), "f")
    num = np.asarray(num, dtype=float)
    n = den.size - 1
    if num.size > den.size:
        raise ValueError("improper transfer function")
    num = np.concatenate([np.zeros(den.size - num.size), num]) / den[0]
    den = den / den[0]
    if n == 0:
        return gain(num[0])
    a = np.zeros((n, n))
    a[0] = -den[1:]
    a[1:, :-1] = np.eye(n - 1)
    b = np.zeros((n, 1))
    b[0, 0] = 1.0
    c = (num[1:] - num[0] * den[1:])[None, :]
    return SS(a, b, c, np.array([[num[0]]]))


def controller(v: Mapping[str, Any], dt: float, enabled: frozenset) -> SS:
    """The controller [x, i] → u without the repetitive block, from each block's
    ``sampled_poly`` (chain.py), folded as the kernel runs the chain."""
    return chain.fold(frozenset(enabled) - {"rc"}, lambda b: from_polys(*b.sampled_poly(v, dt)), gain, stack)


def plant_sampled(v: Mapping[str, Any], dt: float, delay: int) -> SS:
    """ZOH plant u[k] → [x[k], i[k]] with ``delay`` samples on u (as :func:`.loops.plant_sampled`)."""
    from .components import zoh_plant

    ad, bd, _ = zoh_plant(v)           # plant.discretize, cached
    n = 3 + int(delay)
    a = np.zeros((n, n))
    a[:3, :3] = ad
    b = np.zeros((n, 1))
    bu = bd[:, 0] * v["amp_gain_A_per_V"]
    if delay:
        a[:3, 3] = bu                       # x⁺ = Ad·x + bu·u[k−1]
        for j in range(4, n):
            a[j - 1, j] = 1.0
        b[n - 1, 0] = 1.0
    else:
        b[:3, 0] = bu
    c = np.zeros((2, n))
    c[0, 0] = c[1, 2] = 1.0
    return SS(a, b, c, np.zeros((2, 1)))


def closed_loop_matrix(v: Mapping[str, Any], enabled: frozenset, delay: int) -> np.ndarray:
    """State matrix of the sampled loop without RC (positive feedback u = K·[x, i])."""
    dt = 1.0 / v["sample_rate_hz"]
    p = plant_sampled(v, dt, delay)
    k = controller(v, dt, enabled)
    n, m = p.n, k.n
    a = np.empty((n + m, n + m))
    a[:n, :n] = p.a + p.b @ k.d @ p.c
    a[:n, n:] = p.b @ k.c
    a[n:, :n] = k.b @ p.c
    a[n:, n:] = k.a
    return a
