"""Rotor analysis: Campbell diagram, whirl labels, stability boundary against the simulator."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev_core.analysis.rotor import campbell, closed_loop, response
from maglev_core.presets import load_preset
from maglev_core.rotor import model
from maglev_core.rotor import scenario as rotor_scenario
from rotor_kick import tilt_growth


@pytest.fixture(scope="module")
def v():
    return dict(load_preset("xu2017-rotor").values)


def _quiet(v, **kw):
    return dict(v, enable_rc=False, enable_cross=False, couple_unbalance_urad=0.0, unbalance_um=0.0,
                runout1_um=0.0, runout2_um=0.0, runout3_um=0.0, warmup_s=0.0, enable_at_s=0.0, **kw)


def test_campbell_forward_mode_rises_backward_falls(v):
    """The conical whirl splits with speed: the forward (nutation) branch rises with Ω,
    the lightly damped backward (precession) branch falls; cylindrical modes do not move."""
    camp = campbell.campbell(_quiet(v), speeds_hz=[0.0, 200.0, 400.0])
    def branch(row, shape, whirl):
        ms = [m for m in row["modes"] if m["shape"] == shape and m["whirl"] == whirl and m["freq_hz"] > 20]
        return ms
    r0, r2, r4 = camp["rows"]
    fwd = [max(m["freq_hz"] for m in branch(r, "conical", "forward")) for r in (r2, r4)]
    assert fwd[1] > fwd[0] > 300.0            # nutation above 300 Hz at 200 Hz (the 320-370)
    bwd = [min(m["freq_hz"] for m in branch(r, "conical", "backward")) for r in (r2, r4)]
    assert bwd[1] < bwd[0]
    cyl = [sorted(m["freq_hz"] for m in r["modes"] if m["shape"] == "cylindrical") for r in (r0, r4)]
    assert cyl[0] and cyl[0][-1] == pytest.approx(cyl[1][-1], rel=1e-6)
    assert camp["excitation_orders"] == [1, 2, 3]


def test_sampled_eigenvalues_agree_with_simulator_at_the_boundary(v):
    """Just inside the Campbell diagram's stability boundary a tilt kick decays, just outside
    it grows, at the rate the closed-loop eigenvalue predicts."""
    q = _quiet(v)
    b = campbell.stability_boundary_hz(q)
    assert b is not None and 100.0 < b < 300.0          # 118.2 Hz with J_p/J_t = 1.40 (224.3 with 0.90)
    for speed, sign in ((b - 5.0, -1), (b + 5.0, +1)):
        worst = max(campbell.modes_at(q, speed)["modes"], key=lambda m: m["growth_per_s"])
        assert math.copysign(1, worst["growth_per_s"]) == sign
        # 1 s after the kick (at +4.8 /s the 1 µm kick stays far from the clearance; over 2 s it would not)
        assert tilt_growth(q, speed, 20000) == pytest.approx(worst["growth_per_s"], rel=0.25, abs=0.3)


def test_table1_rc_band_and_what_cross_feedback_adds(v):
    """On the steel rotor (J_p/J_t = 1.40) Table 1's k_rc = 0.8 without compensation is stable at
    the paper's 200 Hz (its band 187–357 Hz) and unstable at 170 Hz (a conical mode); velocity
    cross-feedback (the preset: c_v = 0.6, k_d = −10) moves the band to 144–286 Hz, 170 Hz inside. The
    simulator agrees at 200 Hz without cross-feedback (RC not held off) and with it."""
    def max_z(vals, speed):
        z = np.linalg.eigvals(closed_loop.build(vals, speed, rc=True).a)
        return np.max(np.abs(z[np.argsort(np.abs(z - 1.0))][4:]))
    assert max_z(dict(v, enable_cross=False), 200.0) < 1.0
    assert max_z(dict(v, enable_cross=False), 170.0) > 1.0
    assert max_z(v, 170.0) < 1.0
    _, plain = rotor_scenario.run_scenario(dict(v, enable_cross=False))
    assert plain["stable"] and plain["rc"]["held_off"] is None
    _, bad = rotor_scenario.run_scenario(dict(v, enable_cross=False, speed_hz=170.0), guard_rc=False)
    assert not bad["stable"]
    _, good = rotor_scenario.run_scenario(dict(v, speed_hz=170.0))
    assert good["stable"] and good["rc"]["held_off"] is None


def test_linear_one_x_response_matches_simulation(v):
    """The 1× prediction of the closed loop (no repetitive control) equals the simulated 1× amplitude."""
    q = dict(v, enable_rc=False, enable_cg=True, couple_unbalance_urad=80.0, runout2_um=0.0, runout3_um=0.0,
             speed_hz=150.0, duration_s=1.0, enable_at_s=0.0)
    pred = response.one_x(q, 150.0)
    tr, _ = rotor_scenario.run_scenario(q)
    last = slice(-8000, None)
    theta = 2 * math.pi * 150.0 * tr["t_s"][last]
    for c in ("x_a", "x_b", "y_b"):
        sig = tr[f"{c}_um"][last]
        amp = 2 * abs(np.mean((sig - sig.mean()) * np.exp(-1j * theta)))
        assert amp == pytest.approx(pred[{"x_a": "ax", "x_b": "bx", "y_b": "by"}[c] + "_um"], rel=0.02)
