"""Issue 8: the one verdict agrees with the simulation over the whole grid
k_g ∈ {500, 950, 1200, 1500, 3000} × RC on/off × speed ∈ {20, 40, 150, 200, 400} Hz ×
computation delay 0/1, and its argument-principle count agrees with the eigenvalues of the
full state matrix wherever both run."""

import numpy as np
import pytest

from maglev_core.analysis.bearing import verdict as V
from maglev_core.analysis.bearing import verdict_grid as G
from maglev_core.presets import load_preset


@pytest.fixture(scope="module")
def base():
    return dict(load_preset("xu2017").values)


def test_verdict_matches_simulation_in_every_cell(base):
    bad = []
    for key, v in G.cells(base):
        ver, sim = G.run_cell(v)
        if not G.agrees(ver["expect"], sim["outcome"]):
            bad.append((key, ver["expect"], ver["reason"], sim))
    assert not bad, bad


@pytest.mark.parametrize("kg,rc,speed", [(kg, True, s) for kg in (500.0, 950.0, 1200.0, 1500.0)
                                          for s in (150.0, 400.0)]
                         + [(950.0, True, 40.0), (950.0, False, 200.0), (3000.0, True, 200.0)])
def test_count_matches_eigenvalues(base, kg, rc, speed):
    for delay in (0, 1):
        v = dict(base, kg=kg, enable_rc=rc, speed_hz=speed, compute_delay_samples=delay)
        lp = V.SampledLoop(v)
        assert lp.count_outside(1.0) == V.full_eigenvalue_count(v)


def test_slow_mode_count_matches_eigenvalues(base):
    """The count on the circle r = e^(-σh) (modes decaying slower than σ) is exact too."""
    from maglev_core.analysis.bearing import loops

    for kg, speed in ((500.0, 200.0), (950.0, 150.0), (1200.0, 400.0)):
        v = dict(base, kg=kg, speed_hz=speed)
        lp = V.SampledLoop(v)
        for sigma in (2.0, 20.0, 60.0):
            r = float(np.exp(-sigma * lp.dt))
            p = loops.sampled_loop(v, frozenset({"cg", "rc"})).poles()
            assert lp.count_outside(r) == int(np.sum(np.abs(p) > r)), (kg, speed, sigma)


@pytest.mark.parametrize("kg,speed", [(3000.0, 200.0), (500.0, 40.0), (500.0, 200.0), (950.0, 400.0),
                                      (500.0, 400.0)])
def test_named_pole_is_the_full_loops_slowest(base, kg, speed):
    """The pole the reason names (the fastest-growing, or the slowest-decaying when stable) is
    the full loop's eigenvalue of largest |z| (the structural DC mode excluded)."""
    from maglev_core.analysis.bearing import loops

    v = dict(base, kg=kg, speed_hz=speed)
    ver = V.linear_verdict(v)
    p, _ = loops.split_dc_mode(loops.sampled_loop(v, frozenset({"cg", "rc"})).poles(), True)
    s = np.log(p[int(np.argmax(np.abs(p)))]) * v["sample_rate_hz"]
    assert ver["pole"]["growth_per_s"] == pytest.approx(s.real, abs=0.05)
    assert ver["pole"]["f_hz"] == pytest.approx(abs(s.imag) / (2 * np.pi), abs=0.05)


def test_clearance_orbit_matches_simulation(base):
    """The predicted radius (offset + orbit) bounds the simulated steady radius and is close to it."""
    from maglev_core.bearing.simulator import Simulator

    for speed in (150.0, 400.0):
        v = dict(base, speed_hz=speed, enable_at_s=0.0, warmup_s=0.0)
        c = V.clearance(v)
        sim = Simulator(v)
        sim.advance(int(1.5 / sim.dt_s))
        tr = sim.advance(int(0.1 / sim.dt_s))
        r = np.hypot(tr["x_um"], tr["y_um"])
        assert r.max() <= c["total_um"] * 1.02
        assert r.max() >= c["total_um"] - 2 * c["orbit_um"] - 1.0
        assert abs(np.mean(r) - c["offset_um"]) < c["orbit_um"] + 1.0


def test_rc_without_cg_is_unstable_or_held_off(base):
    """RC without C_g ramps against gravity; with the lift-off logic the kernel holds RC off
    while C_g is off, and the verdict follows it (the loop simulated is then PID only)."""
    assert V.linear_verdict(dict(base, enable_cg=False, liftoff_logic=False))["level"] == "unstable"
    held = V.linear_verdict(dict(base, enable_cg=False))
    assert held["loop"] == "PID" and held["level"] != "unstable" and "held off" in held["note"]


def test_ranges_are_for_the_loop_as_switched(base):
    """The k_g range and the RC speed band come from the same count as the verdict: with RC
    on the k_g limit is the full loop's (1392, as `maglev analyze`'s sampled_with_rc), without
    RC the PID + C_g loop's (914.1); the RC band at the paper's gains starts at 65.2 Hz."""
    on = V.kg_range(base)["range"]
    off = V.kg_range(dict(base, enable_rc=False))["range"]
    assert on[0] == 0.0 and on[1] == pytest.approx(1392.2, abs=1.0)
    assert off[1] == pytest.approx(914.1, abs=0.5)
    bands = V.rc_speed_bands(base)["bands_hz"]
    assert len(bands) == 1 and bands[0][0] == pytest.approx(65.2, abs=0.3) and bands[0][1] == 400.0
    # k_g = 950 with RC: the loop without RC is unstable, with RC it is stable from 93 Hz
    b950 = V.rc_speed_bands(dict(base, kg=950.0))["bands_hz"]
    assert b950 and b950[0][0] == pytest.approx(93.3, abs=0.5)
    for speed in (90.0, 100.0):
        lv = V.linear_verdict(dict(base, kg=950.0, speed_hz=speed))
        assert (lv["level"] != "unstable") == (speed > b950[0][0])
