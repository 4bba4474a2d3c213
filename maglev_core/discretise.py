"""Sampled versions of the continuous models: zero-order hold and Tustin, as scipy computes them.

* :func:`zoh` -- exact zero-order-hold discretisation of ``ẋ = A·x + B·u``::

      expm([[A, B], [0, 0]]·dt) = [[A_d, B_d], [0, I]]

  (the plants: bearing/plant.py, rotor/model.py, the table's amplifier lag in table/chain.py).
* :func:`tustin` -- the bilinear (Tustin) transform of a SISO transfer function ``num/den``
  (descending powers of s), i.e. the generalised bilinear transform with α = 1/2 on its
  controller-canonical state space::

      A_d = (I − α·dt·A)⁻¹ (I + (1−α)·dt·A),   B_d = (I − α·dt·A)⁻¹ dt·B,
      C_d = C (I − α·dt·A)⁻¹,                  D_d = D + α·C·B_d

  and back to ``(num_d, den_d)`` in powers of z⁻¹ (the RC's F_L and C_f in
  bearing/repetitive.py).

Both are the formulas of ``scipy.signal.cont2discrete`` (``method="zoh"`` and
``method="bilinear"``; for a transfer function also its ``tf2ss`` / ``ss2tf`` steps) written
out with the same numpy / scipy.linalg operations in the same order, so the results are
bit-identical to scipy's (tests/test_discretise.py compares them on random systems with
``np.array_equal``). Why not call scipy.signal: importing it costs ~0.4 s of CPU (scipy 1.17
rewrites the docstrings of its ~650 functions at import, and it pulls in scipy.stats), and
the dashboard's start-up needs only these two formulas; ``scipy.linalg`` (``expm``,
``solve``) is the library that does the work here.
"""

from __future__ import annotations

import numpy as np
from scipy import linalg

#: the bilinear (Tustin) transform is the generalised bilinear transform with this α
TUSTIN_ALPHA = 0.5


def zoh(a, b, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(A_d, B_d) of the exact zero-order hold of ``(A, B)`` at sample period ``dt``
    (= ``scipy.signal.cont2discrete((A, B, C, D), dt, method="zoh")[:2]``)."""
    a, b = np.atleast_2d(np.asarray(a)), np.atleast_2d(np.asarray(b))
    n, m = a.shape[0], b.shape[1]
    em = np.vstack((np.hstack((a, b)), np.hstack((np.zeros((m, n)), np.zeros((m, m))))))
    ms = linalg.expm(dt * em)[:n, :]
    return ms[:, 0:a.shape[1]], ms[:, a.shape[1]:]


def tustin(num, den, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """(num_d, den_d) of the Tustin transform of the SISO ``num/den`` (descending powers of
    s) at sample period ``dt``, as flat arrays in powers of z⁻¹ with ``den_d[0] = 1``
    (= ``np.ravel`` of ``scipy.signal.cont2discrete((num, den), dt, method="bilinear")[:2]``)."""
    a, b, c, d = _tf2ss(num, den)
    alpha = TUSTIN_ALPHA
    eye = np.eye(a.shape[0])
    ima = eye - alpha * dt * a
    ad = linalg.solve(ima, eye + (1.0 - alpha) * dt * a)
    bd = linalg.solve(ima, dt * b)
    cd = linalg.solve(ima.transpose(), c.transpose()).transpose()
    dd = d + alpha * np.dot(c, bd)
    return _ss2tf(ad, bd, cd, dd)


def _tf2ss(num, den) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Controller canonical form of a proper SISO ``num/den`` (scipy.signal.tf2ss after its
    normalize: leading zeros of ``den`` dropped, both divided by ``den[0]``)."""
    den = np.atleast_1d(np.asarray(den, dtype=float))
    num = np.atleast_1d(np.asarray(num, dtype=float))
    if num.ndim != 1 or den.ndim != 1:
        raise ValueError("tustin takes a SISO transfer function (1-D num and den)")
    nonzero = np.flatnonzero(den)
    if nonzero.size == 0:
        raise ValueError("the denominator must have a nonzero coefficient")
    den = den[nonzero[0]:]
    num, den = num / den[0], den / den[0]
    lead = 0                                   # leading numerator coefficients that are ~0
    while lead < num.size - 1 and abs(num[lead]) <= 1e-14:
        lead += 1
    num = num[lead:]
    k = den.size
    if num.size > k:
        raise ValueError("improper transfer function: num is longer than den")
    num = np.hstack((np.zeros(k - num.size), num))[np.newaxis, :]
    d = np.atleast_2d(num[:, 0])
    if k == 1:
        return np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), d.reshape((1, 1))
    a = np.r_[-np.array([den[1:]]), np.eye(k - 2, k - 1)]
    b = np.eye(k - 1, 1)
    c = num[:, 1:] - np.outer(num[:, 0], den[1:])
    return a, b, c, d.reshape((1, 1))


def _ss2tf(a, b, c, d) -> tuple[np.ndarray, np.ndarray]:
    """Transfer function of a SISO state space (scipy.signal.ss2tf), flattened."""
    den = np.poly(a)
    num = np.poly(a - np.dot(b, np.atleast_2d(c[0, :]))) + (d[0] - 1) * den
    return np.ravel(num), np.ravel(den)
