"""The whole rotor's steady scenario (issue 24): "stable" means not growing in any coordinate of the
rotor's motion (tilt included), and the repetitive controller (RC) runs only inside its stable band."""

from __future__ import annotations

import numpy as np
import pytest

from maglev_core.analysis.rotor import campbell
from maglev_core.bearing import scenario as bearing_scenario
from maglev_core.presets import load_preset
from maglev_core.rotor import rc_guard
from maglev_core.rotor import scenario as rotor_scenario


@pytest.fixture(scope="module")
def v():
    return dict(load_preset("xu2017-rotor").values)


def test_a_growing_tilt_is_not_stable(v):
    """The issue's case: PID + C_g (no RC, no cross-feedback) above its 118 Hz limit, here 150 Hz,
    tilt never excited (the special case that equals xu2017): the backward conical whirl grows
    (25.8 /s, the loop's eigenvalue) from round-off while the displacements at the bearings show
    only the steady 1× response. Reported stable before (its trend looked at x at each bearing
    only); the preset at 200 Hz stays stable."""
    q = dict(v, speed_hz=150.0, enable_rc=False, enable_cross=False, couple_unbalance_urad=0.0, duration_s=1.0)
    _, rep = rotor_scenario.run_scenario(q)
    tnd = rep["trend"]
    worst = max(campbell.modes_at(q, 150.0)["modes"], key=lambda m: m["growth_per_s"])
    assert not rep["touchdown"]
    assert not rep["stable"] and tnd["growing"]
    assert tnd["fastest"].startswith("tilt_") and tnd["envelope_growth_per_s"] == pytest.approx(
        worst["growth_per_s"], rel=0.2)
    assert abs(tnd["per_coordinate"]["x_a_um"]) < bearing_scenario.GROWTH_TOL_PER_S    # hidden at the bearings
    _, bearing = bearing_scenario.run_scenario(dict(load_preset("xu2017").values, speed_hz=150.0, enable_rc=False), 1.0)
    assert bearing["stable"]                      # the single-axis model cannot grow a tilt
    _, preset = rotor_scenario.run_scenario(v)
    assert preset["stable"] and not preset["trend"]["growing"] and preset["rc"]["held_off"] is None


@pytest.mark.parametrize("channel", ["x_a_um", "y_a_um", "x_b_um", "y_b_um"])
def test_growth_in_any_one_coordinate_is_caught(v, channel):
    """Synthetic traces: a 200 Hz orbit of 10 µm at both bearings, and a 50 Hz component of
    1e-4 µm growing at 5 /s on one channel only. Its envelope at that bearing is the orbit's, so
    only the tilt and the centre's shift show it; without it the verdict is "not growing", and
    round-off (1e-13 µm of noise on the tilt) is not growth."""
    dt = 5e-5
    t = np.arange(int(0.6 / dt)) * dt
    rng = np.random.default_rng(1)
    base = {f"{a}_{e}_um": 10.0 * (np.cos if a == "x" else np.sin)(2 * np.pi * 200.0 * t) for e in "ab" for a in "xy"}
    q = dict(v, speed_hz=200.0, enable_at_s=0.0)
    calm = dict(base, t_s=t, x_b_um=base["x_b_um"] + 1e-13 * rng.standard_normal(t.size))
    assert not rotor_scenario.trend(calm, q)["growing"]
    grown = dict(base, t_s=t)
    grown[channel] = grown[channel] + 1e-4 * np.exp(5.0 * t) * np.sin(2 * np.pi * 50.0 * t)
    tnd = rotor_scenario.trend(grown, q)
    assert tnd["growing"] and tnd["envelope_growth_per_s"] == pytest.approx(5.0, rel=0.1)
    assert tnd["fastest"] in (f"tilt_{channel[0]}_urad", f"{channel[0]}_cm_um")
    assert abs(tnd["per_coordinate"][channel]) < 0.1


def _speeds(bands):
    """Every 30 Hz from 10 to 400 Hz, and 3 Hz either side of each band edge inside it."""
    grid = set(np.arange(10.0, 400.0 + 1e-9, 30.0).round(6).tolist())
    grid.update(s for lo, hi in bands for e in (lo, hi) for s in (e - 3.0, e + 3.0) if 10.0 <= s <= 400.0)
    return sorted(grid)


def test_steady_sweep_runs_rc_only_inside_its_band(v):
    """Speeds 10–400 Hz (the preset's 2 s): RC is held off exactly outside the band of
    ``campbell.rc_speed_bands`` (computed here directly), and then the run is the run with RC
    switched off, sample for sample; the report says why. No run touches down (issue 24: C_g held
    off near the cylindrical resonance, ``cg_guard``; the displacement cross-feedback holds PID +
    C_g above RC's band); where C_g is held off, RC is held off with it (it needs C_g)."""
    bands = campbell.rc_speed_bands(v)
    assert bands and bands[0][0] == pytest.approx(144.4, abs=0.5) and bands[0][1] == pytest.approx(286.1, abs=0.5)
    held = on = 0
    for s in _speeds(bands):
        q = dict(v, speed_hz=s)
        tr, rep = rotor_scenario.run_scenario(q)
        inside = any(lo <= s <= hi for lo, hi in bands)
        assert rep["rc"]["switched_on"]
        assert (rep["rc"]["held_off"] is None) == inside, s
        assert not rep["touchdown"] and rep["stable"], s
        if rep["cg"]["held_off"]:     # RC held off because C_g is: not the band's reason
            held += 1
            assert rep["rc"]["held_off"].endswith("it runs only with C_g, which is held off there")
            continue
        if inside:
            on += 1
            if rep["touchdown"]:
                _, off = rotor_scenario.run_scenario(dict(q, enable_rc=False))
                assert off["touchdown"], s
            else:
                assert rep["stable"], s
        else:
            held += 1
            assert rep["rc"]["held_off"].startswith(f"RC held off at {s:g} Hz") and not rep["rc"]["running"]
            assert rc_guard.band_text(bands) in rep["rc"]["held_off"]        # "stable only for 180.3–400 Hz"
            off, rep_off = rotor_scenario.run_scenario(dict(q, enable_rc=False))
            for k in ("x_a_um", "y_b_um", "i_ax_A", "u_by_V"):
                np.testing.assert_array_equal(tr[k], off[k], err_msg=f"{s} Hz {k}")
            assert rep["touchdown"] == rep_off["touchdown"]
    assert held >= 6 and on >= 6


def test_rc_outside_its_band_unguarded_touches_down(v):
    """What the guard prevents: at 100 Hz RC switched on anyway (``guard_rc=False``, the steady
    scenario before) grows the tilt (and touches down within 2 s); held off, the rotor levitates."""
    q = dict(v, speed_hz=100.0)
    _, bad = rotor_scenario.run_scenario(q, guard_rc=False)
    assert bad["touchdown"] and not bad["stable"] and bad["rc"]["held_off"] is None
    _, good = rotor_scenario.run_scenario(q)
    assert not good["touchdown"] and good["stable"] and "144.4–286.1 Hz" in good["rc"]["held_off"]


def test_without_cg_rc_is_held_off_at_every_speed(v):
    assert "without C_g" in rc_guard.held_off(dict(v, enable_cg=False))
    assert rc_guard.held_off(dict(v, enable_rc=False)) is None
    assert rc_guard.held_off(v) is None                          # the preset's 200 Hz is inside the band


_DECIDE = """
import json, sys
from maglev_core.presets import load_preset
from maglev_core.rotor import rc_guard
v = dict(load_preset("xu2017-rotor").values, **json.loads(sys.argv[1]))
print(json.dumps({"held_off": rc_guard.held_off(v), "imported_control": "control" in sys.modules}))
"""


def _decide(tmp_path, change: dict, cache: str) -> dict:
    import json
    import os
    import subprocess
    import sys

    env = dict(os.environ, MAGLEV_CACHE_DIR=cache)
    out = subprocess.run([sys.executable, "-c", _DECIDE, json.dumps(change)], capture_output=True, text=True,
                         env=env, timeout=600, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_the_decision_is_kept_on_disk_so_a_plain_run_needs_no_python_control(tmp_path):
    """A fresh process decides (python-control imported) and keeps the decision; the next one
    reads it without importing python-control; other values decide afresh."""
    cache = str(tmp_path / "cache")
    first = _decide(tmp_path, {"speed_hz": 200.0}, cache)        # inside the band: no band needed
    assert first == {"held_off": None, "imported_control": True}
    assert len(list((tmp_path / "cache").glob("*.json"))) == 1
    again = _decide(tmp_path, {"speed_hz": 200.0}, cache)
    assert again == {"held_off": None, "imported_control": False}
    other = _decide(tmp_path, {"speed_hz": 200.0, "krc": 0.7}, cache)
    assert other["imported_control"] and len(list((tmp_path / "cache").glob("*.json"))) == 2


def test_the_disk_cache_can_be_moved_or_switched_off(monkeypatch, tmp_path):
    monkeypatch.setenv(rc_guard.CACHE_ENV, "off")
    assert rc_guard.cache_dir() is None
    monkeypatch.setenv(rc_guard.CACHE_ENV, str(tmp_path))
    assert rc_guard.cache_dir() == tmp_path
    monkeypatch.delenv(rc_guard.CACHE_ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert rc_guard.cache_dir() == tmp_path / "maglev" / "rc_guard"


def test_a_live_simulator_takes_a_hold_and_its_release(v):
    """``Simulator.hold_rc`` (queued, as ``set``): RC ramps out over switch_ramp_s and stays off,
    the status and the page's status line carry the reason; released, RC runs again."""
    import threading

    from maglev_core.rotor import Simulator

    sim = Simulator(dict(v, speed_hz=120.0))
    sim.advance(4000)                                            # RC on at 0.1 s
    assert sim.status()["rc_active"] and sim.status()["rc_held_off"] is None
    reason = rc_guard.held_off(dict(v, speed_hz=120.0))
    caller = threading.Thread(target=sim.hold_rc, args=(reason,))
    caller.start()
    caller.join()
    sim.advance(1)
    assert 0.0 < sim.status()["rc_weight"] < 1.0 and sim.status()["rc_held_off"] == reason   # ramping out
    sim.advance(int(round(v["switch_ramp_s"] / sim.dt_s)) + 100)
    st = sim.status()
    assert not st["rc_active"] and st["rc_weight"] == 0.0 and st["rc_held_off"] == reason
    sim.hold_rc(None)
    sim.advance(2000)
    assert sim.status()["rc_active"] and sim.status()["rc_held_off"] is None
    pytest.importorskip("viser")
    from app.view_base import _status_flags

    assert reason in _status_flags(st) and "RC on" not in _status_flags(st)
