"""Hu 2009 table analysis against independent computations."""

import control
import numpy as np
import pytest

from maglev_core.analysis.table import loops as table, report as table_report
from maglev_core.presets import load_preset


@pytest.fixture(scope="module")
def hu2009():
    return dict(load_preset("hu2009").values)


@pytest.mark.parametrize("j", [0, 1, 2])
def test_sampled_poles_match_python_control_feedback(hu2009, j):
    dt = 1.0 / hu2009["sample_rate_hz"]
    kp, ki, kd = table.gains(hu2009, table.AXES[j])
    pd = control.sample_system(table.axis_plant(hu2009, j), dt, method="zoh")
    p, i, d = table.pid_sampled_parts(hu2009, dt)
    cl = control.feedback(pd * (kp * p + ki * i + kd * d), 1)
    ref = np.sort_complex(control.poles(control.minreal(cl, verbose=False)))
    ours = np.sort_complex(table.sampled_poles(hu2009, j, kp, ki, kd))
    np.testing.assert_allclose(ours, ref, atol=1e-6)


def test_heave_poles_near_the_documented_design(hu2009):
    """docs/table.md: heave placed at s² + 2·0.55·24·s + 24² (amplifier lag ignored there)."""
    rep = table_report.axis_report(hu2009, 0)
    slow = rep["poles_continuous"][0]
    assert slow["wn_rad_s"] == pytest.approx(24.0, rel=0.05)
    assert slow["zeta"] == pytest.approx(0.55, abs=0.05)
    assert rep["stable"]


def test_map_agrees_with_the_one_dimensional_ranges(hu2009):
    rep = table_report.axis_report(hu2009, 0)
    m = rep["map"]
    kp = np.asarray(m["kp"])
    kd0 = rep["gains"]["kd"]
    lo, hi = rep["kp_range_sampled"]
    for kp_test, want in ((0.5 * lo, False), (1.5 * lo, True), (0.9 * hi, True), (1.1 * hi, False)):
        pole = np.max(np.abs(table.sampled_poles(hu2009, 0, kp_test, rep["gains"]["ki"], kd0)))
        assert (pole < 1) == want, kp_test
    assert 0 < m["stable_fraction"] < 1
    assert kp[0] == 0.0
