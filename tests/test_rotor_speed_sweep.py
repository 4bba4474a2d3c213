"""Issue 24: the steady scenario of ``xu2017-rotor`` never touches down at a speed in 10–400 Hz.

A coarse sweep of short runs (0.6 s each: PID-only levitation, C_g + RC switched on at 0.1 s,
every switch-on transient inside the run). On main the preset touched down at 40 Hz (C_g's
zero-power offset + the 1× response of the 44 Hz cylindrical mode) and from ≈ 380 Hz (above
218.5 Hz PID + C_g + c_v 0.6 lost the backward conical whirl, and RC's band ended at 383 Hz).
Here C_g is held off near the cylindrical resonance (``rotor/cg_guard.py``) and the displacement
cross-feedback k_d = −10 N·m·s/rad holds PID + C_g over the whole range (docs/rotor.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from maglev_core.presets import load_preset
from maglev_core.rotor import cg_guard, scenario

SPEEDS_HZ = (10.0, 40.0, 100.0, 200.0, 300.0, 380.0, 400.0)
DURATION_S = 0.6


@pytest.fixture(scope="module")
def sweep():
    v = dict(load_preset("xu2017-rotor").values)
    out = {}
    for sp in SPEEDS_HZ:
        tr, rep = scenario.run_scenario(dict(v, speed_hz=sp), DURATION_S)
        orbit = max(float(np.max(np.hypot(tr[f"x_{p}_um"], tr[f"y_{p}_um"]))) for p in "ab")
        out[sp] = (rep, orbit)
    return v, out


@pytest.mark.parametrize("speed_hz", SPEEDS_HZ)
def test_no_touchdown(sweep, speed_hz):
    v, out = sweep
    rep, orbit = out[speed_hz]
    assert not rep["touchdown"] and not rep["saturated"], (speed_hz, rep["cg"], rep["rc"])
    assert orbit < v["clearance_um"], speed_hz


def test_which_blocks_run_where(sweep):
    """C_g is held off only near the cylindrical resonance (40 Hz), RC runs only inside its band
    (here 200 Hz), and above the band PID + C_g + cross-feedback holds the rotor alone."""
    _, out = sweep
    cg_held = {sp for sp, (rep, _) in out.items() if rep["cg"]["held_off"]}
    rc_running = {sp for sp, (rep, _) in out.items() if rep["rc"]["running"]}
    assert cg_held == {40.0}
    assert rc_running == {200.0}
    for sp in (300.0, 380.0, 400.0):
        rep = out[sp][0]
        assert rep["cg"]["running"] and rep["rc"]["held_off"].startswith(f"RC held off at {sp:g} Hz")
    assert out[40.0][0]["rc"]["held_off"].endswith("it runs only with C_g, which is held off there")


def test_cg_guard_predicts_the_orbit_that_touched_down():
    """The guard's prediction at 40 Hz (zero-power offset + 1× with C_g) is over the clearance, and
    C_g switched on anyway there (``guard_cg=False``) touches down, as on main."""
    v = dict(load_preset("xu2017-rotor").values, speed_hz=40.0)
    off = cg_guard.zero_power_offset_um(v)
    assert off[0] == pytest.approx(60.5, abs=0.1)
    assert max(cg_guard.predicted_orbit_um(v, 40.0)) > v["clearance_um"]
    _, bad = scenario.run_scenario(v, DURATION_S, guard_cg=False)
    assert bad["touchdown"]
