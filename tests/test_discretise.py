"""maglev_core.discretise reproduces scipy.signal.cont2discrete bit for bit (zoh, bilinear)."""

import numpy as np
import pytest
from scipy.signal import cont2discrete

from maglev_core import discretise


@pytest.mark.parametrize("seed", range(20))
def test_zoh_is_scipys_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 13)), int(rng.integers(1, 9))
    a = rng.normal(size=(n, n)) * 10.0 ** rng.uniform(-2, 4)
    b = rng.normal(size=(n, m)) * 10.0 ** rng.uniform(-3, 3)
    dt = 10.0 ** rng.uniform(-6, -2)
    ref = cont2discrete((a, b, np.zeros((1, n)), np.zeros((1, m))), dt, method="zoh")
    ad, bd = discretise.zoh(a, b, dt)
    assert np.array_equal(ad, ref[0]) and np.array_equal(bd, ref[1])


@pytest.mark.parametrize("seed", range(30))
def test_tustin_is_scipys_bit_for_bit(seed):
    rng = np.random.default_rng(100 + seed)
    order = int(rng.integers(1, 5))
    den = np.r_[rng.uniform(0.1, 3.0), rng.uniform(0.1, 1e4, size=order)]
    num = rng.normal(size=int(rng.integers(1, order + 2))) * 10.0 ** rng.uniform(-2, 3)
    dt = 10.0 ** rng.uniform(-6, -3)
    numd, dend, _ = cont2discrete((num, den), dt, method="bilinear")
    got_num, got_den = discretise.tustin(num, den, dt)
    assert np.array_equal(got_num, np.ravel(numd)) and np.array_equal(got_den, np.ravel(dend))


def test_tustin_of_the_repetitive_filters_as_lists():
    """The call sites' form: Python lists, first order (F_L, C_f of Xu 2017)."""
    for num, den in (([900.0], [1.0, 900.0]), ([1.0, 3000.0], [0.4, 3000.0])):
        ref = cont2discrete((num, den), 5e-5, method="bilinear")
        got = discretise.tustin(num, den, 5e-5)
        assert np.array_equal(got[0], np.ravel(ref[0])) and np.array_equal(got[1], np.ravel(ref[1]))


def test_tustin_refuses_what_it_does_not_do():
    with pytest.raises(ValueError, match="improper"):
        discretise.tustin([1.0, 2.0, 3.0], [1.0, 1.0], 1e-3)
    with pytest.raises(ValueError, match="nonzero"):
        discretise.tustin([1.0], [0.0, 0.0], 1e-3)
