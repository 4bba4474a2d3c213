"""Run-up of the whole rotor: repetitive control faded in only inside its band, 1× vs the linear model."""

from __future__ import annotations

import numpy as np
import pytest

from maglev_core.presets import load_preset
from maglev_core.rotor import scenario


@pytest.fixture(scope="module")
def run():
    v = dict(load_preset("xu2017-rotor").values, scenario="run-up", runup_start_hz=120.0, runup_top_hz=400.0,
             runup_rate_hz_s=400.0)
    return v, *scenario.run_scenario(v)


def test_speed_ramps_up_and_down(run):
    v, tr, rep = run
    assert tr["speed_hz"].max() == pytest.approx(400.0, abs=0.5)
    assert tr["speed_hz"][0] == pytest.approx(120.0) and tr["speed_hz"][-1] == pytest.approx(120.0, abs=1.0)
    assert rep["stable"] and not rep["touchdown"]


def test_rc_fades_in_only_inside_its_band(run):
    v, tr, rep = run
    lo, hi = rep["metrics"]["rc_band_hz"]
    g = tr["rc_gain"]
    outside = (tr["speed_hz"] < lo) | (tr["speed_hz"] > hi)
    on = tr["t_s"] >= v["enable_at_s"]
    assert np.all(g[~on] == 0.0)
    inside = on & ~outside
    assert np.any(g[inside] == 1.0)
    # bumpless: the gain never jumps by more than one fade step
    assert np.max(np.abs(np.diff(g))) <= (1.0 / v["sample_rate_hz"]) / v["rc_fade_s"] + 1e-12
    # outside the band it only ever decreases
    d = np.diff(g)
    assert np.all(d[outside[1:] & on[1:]] <= 0.0)


def test_one_x_response_follows_the_linear_prediction(run):
    """Above 290 Hz (past the transients of the switch-on and of RC's fade-in at the whole rotor's
    band edge, ≈ 180 Hz) the 1× displacement at both bearings equals the closed-loop prediction
    within 10 % while ramping at 400 Hz/s. The 1×
    current is not compared: the repetitive controller has not converged at that ramp rate
    (docs/rotor.md)."""
    v, tr, rep = run
    m, p = rep["response"]["measured"], rep["response"]["predicted"]
    n = len(p["speed_hz"])
    checked = 0
    for k in range(n):
        if p["speed_hz"][k] < 290.0:
            continue
        for c in ("ax", "by"):
            assert m[f"{c}_um"][k] == pytest.approx(p[f"{c}_um"][k], rel=0.10), (c, m["speed_hz"][k])
            checked += 1
    assert checked > 15
