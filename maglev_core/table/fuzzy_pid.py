"""Fuzzy self-tuning of the PID gains: Hu 2009 section 3 (Table 1, Table 2, eq. 26–28).

* Inputs E (error) and E_C (its rate), each quantised onto the fuzzy domain [−3, 3]
  (Table 1: E's basic domain [−3, 3] with factor 1; E_C's [−1, 1] with factor 3). Values
  beyond the domain are clipped to its edge (NB or PB with membership 1).
* Seven triangular sets NB, NM, NS, ZO, PS, PM, PB centred on −3 … 3, each reaching zero at
  its neighbours' centres (so memberships of a crisp input sum to 1).
* The 49 rules of Table 2 (rows E, columns E_C); the same table serves ΔK_p, ΔK_i, ΔK_d.
* Rule strength = min of the two memberships (eq. 26); output = weighted average of the
  consequent sets' centres (eq. 27).
* K = K_0 + ΔK for each of K_p, K_i, K_d (eq. 28). Output sets have centres
  −1, −2/3, … 1 times each output's domain, so one inference gives all three corrections.

``infer`` is compiled with numba and runs every sample in the kernel; ``infer_all`` is the
literal 49-rule evaluation it is tested against.
"""

from __future__ import annotations

import numba
import numpy as np

LABELS = ("NB", "NM", "NS", "ZO", "PS", "PM", "PB")

#: Table 2 as printed: row = E (NB … PB), column = E_C (NB … PB).
TABLE2_TEXT = """
PB PB PM PM PS ZO ZO
PB PB PM PS PS ZO NS
PM PM PM PS ZO NS NS
PM PM PS ZO NS NM NM
PS PS ZO NS NS NM NM
PS ZO NS NM NM NM NB
ZO ZO NM NM NM NB NB
"""

#: Table 2 as consequent indices −3 (NB) … +3 (PB); RULES[e_set, ec_set].
RULES = np.array([[LABELS.index(w) - 3 for w in row.split()] for row in TABLE2_TEXT.strip().splitlines()],
                 dtype=np.float64)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def memberships(x, out):
    """Memberships of crisp ``x`` (fuzzy domain [−3, 3], clipped) in NB … PB, written to ``out[7]``."""
    if x < -3.0:
        x = -3.0
    elif x > 3.0:
        x = 3.0
    for j in range(7):
        m = 1.0 - abs(x - (j - 3.0))
        out[j] = m if m > 0.0 else 0.0


def infer_all(e_q: float, ec_q: float, rules: np.ndarray = RULES) -> float:
    """Reference: eq. 26–27 literally, over all 49 rules (plain Python, for tests and docs)."""
    mu_e, mu_ec = np.empty(7), np.empty(7)
    memberships.py_func(e_q, mu_e)
    memberships.py_func(ec_q, mu_ec)
    w = np.minimum.outer(mu_e, mu_ec)                     # eq. 26 for every rule
    return float(np.sum(w * rules) / (3.0 * np.sum(w)))   # eq. 27


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _active(x):
    """Lower active set index j (0..5) and the membership of set j + 1, for clipped ``x``."""
    if x < -3.0:
        x = -3.0
    elif x > 3.0:
        x = 3.0
    j = int(np.floor(x + 3.0))
    if j > 5:
        j = 5
    return j, x + 3.0 - j


@numba.njit(cache=True, nogil=True, error_model="numpy")
def infer(e_q, ec_q, rules):
    """Normalised correction s ∈ [−1, 1] for quantised inputs (eq. 26–27).

    With triangles that overlap only their neighbours, at most 2 sets of each input are
    non-zero, so at most 4 of the 49 rules have non-zero strength; the others add 0 to both
    sums of eq. 27 and are skipped. ``infer_all`` evaluates all 49 and must agree (tests).
    """
    je, we = _active(e_q)
    jc, wc = _active(ec_q)
    num = 0.0
    den = 0.0
    for a in range(2):
        me = we if a == 1 else 1.0 - we
        for b in range(2):
            mc = wc if b == 1 else 1.0 - wc
            w = me if me < mc else mc                     # eq. 26
            num += w * rules[je + a, jc + b]
            den += w
    return num / (3.0 * den)                              # eq. 27 (den ≥ 1 always)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def gains(kp0, ki0, kd0, e_q, ec_q, dkp, dki, dkd, rules, out):
    """eq. 28: out[0..2] = (K_p, K_i, K_d) = base + s·domain, floored at 0. Returns s."""
    s = infer(e_q, ec_q, rules)
    kp = kp0 + s * dkp
    ki = ki0 + s * dki
    kd = kd0 + s * dkd
    out[0] = kp if kp > 0.0 else 0.0
    out[1] = ki if ki > 0.0 else 0.0
    out[2] = kd if kd > 0.0 else 0.0
    return s
