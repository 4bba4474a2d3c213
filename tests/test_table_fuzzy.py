"""Hu 2009 fuzzy tuner (section 3): Table 2 read correctly, eq. 26–28, and an independent oracle."""

import numpy as np
import pytest

from maglev_core.table.fuzzy_pid import LABELS, RULES, gains, infer, infer_all, memberships

skfuzzy = pytest.importorskip("skfuzzy")


def test_table2_corners_and_centre():
    # rows E, columns E_C, as printed
    assert LABELS[int(RULES[0, 0]) + 3] == "PB"     # E = NB, E_C = NB
    assert LABELS[int(RULES[0, 6]) + 3] == "ZO"     # E = NB, E_C = PB
    assert LABELS[int(RULES[6, 0]) + 3] == "ZO"     # E = PB, E_C = NB
    assert LABELS[int(RULES[6, 6]) + 3] == "NB"
    assert LABELS[int(RULES[3, 3]) + 3] == "ZO"
    assert LABELS[int(RULES[1, 6]) + 3] == "NS"     # E = NM, E_C = PB
    assert LABELS[int(RULES[5, 1]) + 3] == "ZO"     # E = PM, E_C = NM
    assert LABELS[int(RULES[6, 2]) + 3] == "NM"     # E = PB, E_C = NS


def test_table2_row_counts():
    # a transcription check independent of position: how often each label occurs
    counts = {lab: int(np.sum(RULES == i - 3)) for i, lab in enumerate(LABELS)}
    assert counts == {"NB": 3, "NM": 10, "NS": 7, "ZO": 9, "PS": 8, "PM": 8, "PB": 4}   # counted by hand


def test_memberships_partition_unity_and_clip():
    mu = np.empty(7)
    for x in np.linspace(-5, 5, 101):
        memberships(x, mu)
        assert mu.sum() == pytest.approx(1.0)
        assert np.count_nonzero(mu) <= 2
    memberships(9.0, mu)
    assert mu[6] == 1.0


def test_at_set_centres_the_output_is_the_rule():
    for i, e in enumerate(range(-3, 4)):
        for j, ec in enumerate(range(-3, 4)):
            assert infer(float(e), float(ec), RULES) == pytest.approx(RULES[i, j] / 3.0)


def _oracle(e, ec):
    """scikit-fuzzy: trimf sets, interp_membership, fmin (eq. 26), product-scaled consequents
    summed, centroid. With equal symmetric output triangles this centroid is exactly eq. 27."""
    from skfuzzy import defuzz, interp_membership, trimf

    u = np.linspace(-3, 3, 6001)
    x_out = np.linspace(-4, 4, 16001)                     # wide enough for whole NB, PB triangles
    sets_in = [trimf(u, [c - 1, c, c + 1]) for c in range(-3, 4)]
    sets_out = [trimf(x_out, [c - 1, c, c + 1]) for c in range(-3, 4)]
    e, ec = np.clip(e, -3, 3), np.clip(ec, -3, 3)
    mu_e = [interp_membership(u, s, e) for s in sets_in]
    mu_ec = [interp_membership(u, s, ec) for s in sets_in]
    agg = np.zeros_like(x_out)
    for i in range(7):
        for j in range(7):
            w = np.fmin(mu_e[i], mu_ec[j])
            agg += w * sets_out[int(RULES[i, j]) + 3]
    return defuzz(x_out, agg, "centroid") / 3.0


def test_against_scikit_fuzzy():
    rng = np.random.default_rng(2009)
    pts = np.vstack([rng.uniform(-3.5, 3.5, size=(60, 2)), [[0.5, 0.5], [-2.25, 1.75], [3.0, -3.0]]])
    for e, ec in pts:
        got = infer(e, ec, RULES)
        assert got == pytest.approx(_oracle(e, ec), abs=2e-4)
        assert got == pytest.approx(infer_all(e, ec), abs=1e-12)


def test_eq28_base_plus_correction_floored_at_zero():
    out = np.empty(3)
    s = gains(0.3, 1.5, 0.003, -3.0, -3.0, 0.05, 0.1, 0.00015, RULES, out)   # NB, NB -> PB: s = +1
    assert s == pytest.approx(1.0)
    assert out == pytest.approx([0.35, 1.6, 0.00315])
    gains(0.01, 0.0, 0.0, 3.0, 3.0, 0.05, 0.1, 0.00015, RULES, out)          # PB, PB -> NB
    assert np.all(out == 0.0)
