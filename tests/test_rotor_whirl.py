"""Whirl direction is physics, not the eigen-solver's choice of basis (analysis/rotor/campbell.py).

The symmetric rotor's translation has no gyroscopic split: its two cylindrical modes share one
eigenvalue (44.343 Hz at every speed), so any combination of their eigenvectors is an
eigenvector, and the forward / backward label of the basis LAPACK happens to return would be
arbitrary (it changed between numpy 2.x releases). The classifier rotates such a pair into its
circular basis first; fed any other basis of the same eigenspace it must give the same modes.
"""

from __future__ import annotations

import numpy as np
import pytest

from maglev_core.analysis.rotor import campbell, closed_loop, repetitive_loop
from maglev_core.presets import load_preset

SPEED_HZ = 306.6666666666667      # a grid speed of the Campbell diagram where the labels flipped


@pytest.fixture(scope="module")
def pair():
    v = dict(load_preset("xu2017-rotor").values)
    loop = closed_loop.build(v, SPEED_HZ, rc=False)
    m = repetitive_loop.modal(loop)
    s = np.log(m.poles.astype(complex)) / loop.dt
    near = np.flatnonzero((np.abs(s.imag / (2 * np.pi) - 44.343) < 0.01))
    assert near.size == 2, s.imag[near]                     # the premise: one degenerate pair
    assert abs(s[near[0]] - s[near[1]]) < campbell.DEGENERATE_REL * abs(s[near[0]])
    return v, loop, m.poles[near], m.vectors[:loop.n_plant, near]


def _labels(modes):
    return [(m["shape"], m["whirl"]) for m in campbell.ordered(modes)]


def test_degenerate_pair_is_one_forward_and_one_backward(pair):
    v, loop, z, vecs = pair
    modes = campbell.classify_modes(v, z, vecs, loop.dt, "loop without RC")
    assert _labels(modes) == [("cylindrical", "forward"), ("cylindrical", "backward")]


@pytest.mark.parametrize("seed", range(6))
def test_any_basis_of_the_pair_gives_the_same_labels(pair, seed):
    v, loop, z, vecs = pair
    rng = np.random.default_rng(seed)
    q, _ = np.linalg.qr(rng.normal(size=(2, 2)) + 1j * rng.normal(size=(2, 2)))   # a random unitary mix
    mixed = vecs @ q
    expect = campbell.classify_modes(v, z, vecs, loop.dt, "x")
    got = campbell.classify_modes(v, z, mixed, loop.dt, "x")
    assert _labels(got) == _labels(expect)
    # the raw labels of the mixed basis are what LAPACK's choice would give: not a guarantee
    raw = [campbell._classify(v, mixed[:, k])[1] for k in range(2)]
    assert set(raw) <= {"forward", "backward"}


def test_circular_basis_vectors_are_purely_forward_and_backward(pair):
    v, _, _, vecs = pair
    fwd, bwd = campbell.circular_basis(v, vecs[:, 0], vecs[:, 1])
    for vec, direction in ((fwd, "forward"), (bwd, "backward")):
        x, y = vec[0], vec[1]
        f, b = abs(x + 1j * y), abs(x - 1j * y)
        assert (b if direction == "forward" else f) < 1e-9 * max(f, b)


def test_split_pair_keeps_its_physical_labels():
    """The conical pair is split by the gyroscopic moment (J_p·Ω): not paired, and the forward
    whirl is the one above the split (it stiffens with speed)."""
    v = dict(load_preset("xu2017-rotor").values)
    conical = [m for m in campbell.modes_at(v, 200.0, count=False)["modes"]
               if m["shape"] == "conical" and m["source"] == "loop without RC"]
    fwd = max(m["freq_hz"] for m in conical if m["whirl"] == "forward")
    bwd = max(m["freq_hz"] for m in conical if m["whirl"] == "backward")
    assert fwd > bwd
