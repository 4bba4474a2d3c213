"""Hu 2009 reproduced figures (step ~6 %, ~0.1 s; the 0.2 mm push returns) and the comparisons."""

import numpy as np
import pytest

from maglev_core.presets import load_preset
from maglev_core.table import run_scenario


@pytest.fixture(scope="module")
def base():
    return load_preset("hu2009").values


@pytest.fixture(scope="module")
def fuzzy(base):
    return run_scenario(base)


@pytest.fixture(scope="module")
def pid(base):
    return run_scenario({**base, "controller": "pid"})


def test_step_reproduces_the_paper(fuzzy):
    _, r = fuzzy
    s = r["metrics"]["step"]
    assert r["stable"] and not r["touchdown"] and r["controller"] == "fuzzy-pid"
    assert 4.0 <= s["overshoot_pct"] <= 8.0          # paper: about 6 %
    assert 0.08 <= s["rise_time_s"] <= 0.12          # paper: about 0.1 s
    assert abs(s["steady_state_error_pct"]) < 0.5    # paper: about 2 %; integral action removes it
    assert s["settling_time_s"] < 0.5


def test_push_returns_and_stays_suspended(fuzzy):
    tr, r = fuzzy
    p = r["metrics"]["push"]
    assert 0.17 <= p["peak_mm"] <= 0.23              # the paper's 0.2 mm
    assert abs(p["final_error_mm"]) < 0.005
    assert p["recovery_time_s"] < 0.6
    t = tr["t_s"]
    after = t > r["metrics"]["push"]["push_duration_s"] + 1.0
    assert not np.any(tr["flags"][after].astype(int) & 1)     # never touched the stops


def test_fixed_pid_differs_and_is_reported(pid, fuzzy):
    _, rp = pid
    _, rf = fuzzy
    assert rp["controller"] == "pid" and rp["stable"]
    # same base gains: the tuner changes the step response measurably (either way)
    assert abs(rp["metrics"]["step"]["overshoot_pct"] - rf["metrics"]["step"]["overshoot_pct"]) > 1.0


def test_identical_pairs_have_no_cross_coupling(fuzzy):
    _, r = fuzzy
    assert r["metrics"]["step"]["roll"]["peak_mrad"] < 1e-9
    assert r["metrics"]["push"]["pitch"]["peak_mrad"] < 1e-9


@pytest.mark.parametrize("decoupling", [True, False])
def test_mismatched_pair_couples_heave_into_roll_and_pitch(base, decoupling):
    _, r = run_scenario({**base, "pair1_strength_pct": -20.0, "decoupling": decoupling})
    assert r["stable"]
    assert r["metrics"]["step"]["roll"]["peak_mrad"] > 1e-3
    assert r["metrics"]["step"]["pitch"]["coupling_pct"] > 0.01


def test_payload_changes_the_equilibrium_current(base):
    _, r0 = run_scenario({**base, "controller": "pid"}, duration_s=0.3)
    _, r1 = run_scenario({**base, "controller": "pid", "payload_kg": 1.0}, duration_s=0.3)
    # 1 kg more needs about 9.81 N / 100.5 N/A ≈ 0.1 A more control current at the nominal gap
    assert r1["metrics"]["max_current_A"] > r0["metrics"]["max_current_A"] + 0.05


def test_deterministic(base):
    a, _ = run_scenario(base, duration_s=0.3)
    b, _ = run_scenario(base, duration_s=0.3)
    for k in a:
        assert np.array_equal(a[k], b[k])
