"""M_x (eq. 11) against the simulator: harmonic current with / without repetitive control."""

import numpy as np
import pytest

from maglev_core.analysis.bearing import attenuation
from maglev_core.bearing import run_scenario


def amplitude(tr, f_hz, window_s=0.1):
    t = tr["t_s"]
    s = t > t[-1] - window_s
    return abs(2 * np.mean(tr["ix_A"][s] * np.exp(-2j * np.pi * f_hz * t[s])))


@pytest.mark.parametrize("order", [1, 2, 3])
def test_sampled_mx_predicts_the_simulated_attenuation(xu2017, order):
    v = {**xu2017, "unbalance_um": 0.0, "runout1_um": 0.0, "runout2_um": 0.0, "runout3_um": 0.0,
         f"runout{order}_um": 5.0}
    f = order * v["speed_hz"]
    without = amplitude(run_scenario({**v, "enable_rc": False}, 1.5)[0], f)
    with_rc = amplitude(run_scenario(v, 1.5)[0], f)
    predicted = attenuation.at_harmonics(v, sampled=True)[order - 1]["abs"]
    assert with_rc / without == pytest.approx(predicted, rel=1e-3)


def test_mx_is_not_zero_at_the_speed_because_F_L_has_gain_below_one(xu2017):
    """Eq. 12-13 claim M_x(jΩ) = 0; eq. 14 only matches the phase, |F_L(jΩ)| < 1 remains."""
    m1 = attenuation.at_harmonics(xu2017, sampled=False)[0]["abs"]
    assert 0.01 < m1 < 0.1
    ideal = attenuation.at_harmonics({**xu2017, "omega_L_rad_s": 100000.0}, sampled=False)[0]["abs"]
    assert ideal < m1 / 50
