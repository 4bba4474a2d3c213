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


def _one_x_ratios(rep, lo_hz: float, hi_hz: float):
    m, p = rep["response"]["measured"], rep["response"]["predicted"]
    return [(c, m["speed_hz"][k], m[f"{c}_um"][k] / p[f"{c}_um"][k]) for k in range(len(p["speed_hz"]))
            if lo_hz <= p["speed_hz"][k] <= hi_hz for c in ("ax", "by")]


def test_one_x_response_follows_the_linear_prediction_without_rc():
    """From 290 to 360 Hz (past the switch-on transient, below RC's band edge) the 1× displacement
    at both bearings equals the closed-loop prediction within 10 % while ramping at 400 Hz/s."""
    v = dict(load_preset("xu2017-rotor").values, scenario="run-up", runup_start_hz=120.0, runup_top_hz=400.0,
             runup_rate_hz_s=400.0, enable_rc=False)
    _, rep = scenario.run_scenario(v)
    ratios = _one_x_ratios(rep, 290.0, 360.0)
    assert len(ratios) > 15
    for c, speed, r in ratios:
        assert r == pytest.approx(1.0, rel=0.10), (c, speed)


def test_one_x_with_rc_converged_equals_the_prediction():
    """Issue 24 point 2: the linear 1× prediction with RC (``response.one_x(rc=True)``) is RC's
    converged state, and a steady run at 250 Hz (inside RC's band, A-x's 1× as small as in the
    run-up, ≈ 1.1 µm) reaches it: all four channels within 2 % over its last 0.2 s (measured
    1.083 / 1.091 µm at A, 9.395 / 9.395 µm at B). The run-up at 400 Hz/s departs from it (A-x up
    to 2.5× near the band's upper part) because RC has not converged while the speed ramps: its
    1× current stays at 0.009–0.020 A against the converged 0.005–0.009 A (docs/rotor.md)."""
    import math

    from maglev_core.analysis.rotor import response

    v = dict(load_preset("xu2017-rotor").values, speed_hz=250.0)
    tr, rep = scenario.run_scenario(v)
    assert rep["rc"]["running"] and not rep["touchdown"]
    t = tr["t_s"]
    sel = t > t[-1] - 0.2
    e = np.exp(-1j * 2.0 * math.pi * 250.0 * t[sel])
    pred = response.one_x(v, 250.0, rc=True)
    for c in ("ax", "ay", "bx", "by"):
        s = tr[f"{c[1]}_{c[0]}_um"][sel]
        measured = 2.0 * abs(np.mean((s - s.mean()) * e))
        assert measured == pytest.approx(pred[f"{c}_um"], rel=0.02), c

