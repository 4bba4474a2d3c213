"""The xu2017 scenario reproduces the paper's figures (Fig. 7, section 4)."""

import math

import pytest

from maglev_core.bearing import plant, run_scenario


@pytest.fixture(scope="module")
def report(xu2017):
    return run_scenario(xu2017)[1]


def test_pid_only_dc_and_peak_to_peak(report, xu2017):
    before = report["metrics"]["before"]
    assert before["dc_current_A"] == pytest.approx(plant.dc_current_A(xu2017), rel=0.01)   # ≈ 0.25 A
    assert before["pp_current_A"] == pytest.approx(0.36, rel=0.03)
    assert abs(before["offset_um"]) < 0.5


def test_low_power_parts_remove_dc_and_harmonics(report, xu2017):
    after = report["metrics"]["after"]
    assert abs(after["dc_current_A"]) < 0.005
    assert report["metrics"]["pp_reduction_pct"] >= 88.3
    assert after["offset_um"] == pytest.approx(plant.zero_power_offset_um(xu2017), rel=0.02)  # ≈ 60 µm
    assert report["stable"] and not report["touchdown"]


def test_power_drop_matches_the_paper(report):
    m = report["metrics"]
    assert m["before"]["supply_current_A"] == pytest.approx(0.49, abs=0.01)
    assert m["after"]["supply_current_A"] == pytest.approx(0.24, abs=0.01)
    assert m["power_saved_W"] == pytest.approx(7.0, abs=0.3)


def test_convergence_time_is_reported(report):
    t = report["metrics"]["settling_time_s"]
    assert 0.0 < t < 0.3 and math.isfinite(t)


def test_without_low_power_parts_nothing_changes(xu2017):
    m = run_scenario(dict(xu2017, enable_cg=False, enable_rc=False))[1]["metrics"]
    assert m["after"]["dc_current_A"] == pytest.approx(m["before"]["dc_current_A"], rel=0.01)
    assert m["after"]["pp_current_A"] == pytest.approx(m["before"]["pp_current_A"], rel=0.05)


def test_cg_alone_removes_dc_but_not_harmonics(xu2017):
    m = run_scenario(dict(xu2017, enable_rc=False, duration_s=0.6))[1]["metrics"]
    assert abs(m["after"]["dc_current_A"]) < 0.005
    assert m["after"]["pp_current_A"] > 0.7 * m["before"]["pp_current_A"]


def test_unstable_kg_is_reported_unstable(xu2017):
    _, r = run_scenario(dict(xu2017, enable_rc=False, kg=3000.0, duration_s=0.6))
    assert not r["stable"]


def test_saturated_limit_cycle_is_not_called_stable(xu2017):
    # far beyond the upper gain margin the loop settles into a clipped oscillation
    _, r = run_scenario(dict(xu2017, kp=2.0, enable_cg=False, enable_rc=False, duration_s=0.3, clearance_um=2000.0))
    assert r["saturated"] and not r["stable"]
