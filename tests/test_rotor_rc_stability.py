"""The whole rotor's loop with the repetitive controller (RC): the argument-principle count of
analysis/rotor/repetitive_loop.py against the dense eigenvalues of the full loop (its delay lines
as states), the Campbell diagram with RC as switched, the run-up's RC band, and the simulator
settling / growing on either side of the RC-induced stability boundary."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev_core.analysis.rotor import campbell, closed_loop, repetitive_loop
from maglev_core.presets import load_preset
from maglev_core.rotor import runup
from rotor_kick import tilt_growth


@pytest.fixture(scope="module")
def v():
    return dict(load_preset("xu2017-rotor").values)


def _dense(v, speed):
    """Poles of the full sampled loop with RC (≈ 230–500 states here), the four DC modes removed."""
    z = np.linalg.eigvals(closed_loop.build(v, speed, rc=True).a)
    return z[np.argsort(np.abs(z - 1.0))][4:]


# (changes to the preset, speed): stable and unstable, with and without cross-feedback, the
# computation delay, C_g off, a pole 7e-6 outside the circle (k_rc = 0.3), eight poles out
# (k_rc = 2), the notch tracking 1× and a fixed one (series on u after RC, as the kernel runs it)
CASES = [({}, 170.0), ({}, 200.0), ({"enable_cross": False}, 300.0), ({"compute_delay_samples": 1}, 200.0),
         ({"krc": 0.3}, 150.0), ({"enable_cg": False}, 250.0), ({"krc": 2.0}, 300.0),
         ({"enable_notch": True}, 200.0), ({"enable_notch": True, "notch_track_order": 0.0, "notch_hz": 500.0}, 250.0)]


@pytest.mark.parametrize("change,speed", CASES)
def test_count_equals_the_dense_eigenvalues_of_the_full_loop(v, change, speed):
    vv = dict(v, **change)
    rl = repetitive_loop.RCLoop(vv, speed, closed_loop.build(vv, speed, rc=False))
    z = _dense(vv, speed)
    assert rl.count_outside() == int(np.sum(np.abs(z) > 1.0))
    if rl.count_outside():
        zp = rl.locate()
        if zp is not None:      # the pole it names is one of the full loop's, the fastest-growing one or close
            assert np.min(np.abs(z - zp)) < 1e-7
            assert abs(zp) <= np.max(np.abs(z)) + 1e-9


def test_campbell_marks_the_rc_instability_of_the_conical_whirl(v):
    """Without cross-feedback the Table 1 RC is unstable at 170 Hz (below its 187–357 Hz band):
    the RC loop's growing pole is the forward conical whirl at 331.7 Hz (+4.0 /s); the diagram
    shows it only with RC as switched."""
    q = dict(v, enable_cross=False)
    with_rc = campbell.modes_at(q, 170.0)
    assert not with_rc["stable"] and with_rc["unstable_poles"] == 2
    rc_mode, = [m for m in with_rc["modes"] if m["source"] == "RC loop"]
    assert (rc_mode["shape"], rc_mode["whirl"]) == ("conical", "forward") and not rc_mode["stable"]
    assert rc_mode["freq_hz"] == pytest.approx(331.7, abs=0.5)
    assert rc_mode["growth_per_s"] == pytest.approx(4.0, abs=0.3)
    assert campbell.modes_at(q, 200.0)["stable"]
    camp = campbell.campbell(v, speeds_hz=[100.0, 200.0, 300.0])
    assert camp["blocks"] == "PID + C_g + RC + cross-feedback"
    assert [r["stable"] for r in camp["rows"]] == [False, True, False]    # RC's band: 144.4–286.1 Hz
    assert camp["unstable_stretches_hz"] == [[100.0, 100.0], [300.0, 300.0]]


def test_rc_without_cg_is_reported_unstable_or_held_off(v):
    row = campbell.modes_at(dict(v, enable_cg=False, liftoff_logic=False), 300.0)
    assert not row["stable"] and row["rc"] and "gravity" in row["note"]
    held = campbell.modes_at(dict(v, enable_cg=False, liftoff_logic=True), 300.0)   # as the kernel runs it
    assert not held["rc"] and "held off" in held["note"]


def test_runup_band_is_the_whole_rotor_band(v):
    """The run-up fades RC in only inside the whole rotor's band (not the cylindrical loop's)."""
    bands = campbell.rc_speed_bands(v)
    lo, hi = runup.rc_band(v)
    assert [lo, hi] == max(bands, key=lambda b: b[1] - b[0])
    assert 141.0 < lo < 147.0 and 283.0 < hi < 289.0          # 144.4–286.1 Hz
    assert np.max(np.abs(_dense(v, lo - 2.0))) > 1.0 > np.max(np.abs(_dense(v, lo + 2.0)))


def test_simulator_settles_inside_and_grows_outside_the_rc_boundary(v):
    """Just below the RC band's lower edge the RC loop's conical whirl grows at the rate of the
    pole the count locates; just inside it the kicked rotor settles at the dense eigenvalues' rate
    (the kick and envelope fit of the no-RC boundary test, tests/rotor_kick.py)."""
    q = dict(v, couple_unbalance_urad=0.0, unbalance_um=0.0, runout1_um=0.0, runout2_um=0.0, runout3_um=0.0,
             warmup_s=0.0, enable_at_s=0.0, gimbal_rate_deg_s=0.0)
    lo = campbell.rc_speed_bands(q)[0][0]
    outside, inside = lo - 20.0, lo + 15.0
    row = campbell.modes_at(q, outside)
    assert not row["stable"]
    grows = max(m["growth_per_s"] for m in row["modes"] if m["source"] == "RC loop")
    assert grows > 0.5
    assert tilt_growth(q, outside, 80000) == pytest.approx(grows, rel=0.1)
    assert campbell.modes_at(q, inside)["stable"]
    decay = math.log(np.max(np.abs(_dense(q, inside)))) * q["sample_rate_hz"]
    assert decay < -0.3
    assert tilt_growth(q, inside, 80000) == pytest.approx(decay, rel=0.25)
