"""The whole rotor's live figures (maglev_core.rotor.figures, the dashboard's rotor table): on
synthetic traces with known means, ripples and a known tilt."""

import numpy as np
import pytest

from maglev_core.presets import load_preset
from maglev_core.rotor.figures import live_metrics, rigid_pose
from maglev_core.rotor.scenario import CHANNELS


def test_live_figures_of_a_tilted_rotor():
    v = dict(load_preset("xu2017-rotor").values)
    za, zb = v["bearing_a_z_m"], v["bearing_b_z_m"]
    dt, n = 5e-5, 4000
    t = np.arange(n) * dt
    ripple = np.sin(2 * np.pi * 200.0 * t)                 # whole periods in the last 50 ms
    tr = {"t_s": t, "supply_A": np.full(n, 0.24), "power_W": np.full(n, 3.0),
          "x_a_um": 90.0 + ripple, "y_a_um": np.full(n, 10.0), "x_b_um": np.full(n, 30.0), "y_b_um": np.full(n, 10.0)}
    for k, c in enumerate(CHANNELS):
        tr[f"i_{c}_A"] = 0.1 * (k + 1) + 0.05 * ripple
    tr["x_a_um"][: n - 1000] = 500.0                        # outside the window: not counted
    m = live_metrics(tr, v, dt, 0.05)
    for k, c in enumerate(CHANNELS):
        dc, pp = m["current_A"][c]
        assert dc == pytest.approx(0.1 * (k + 1), abs=1e-9) and pp == pytest.approx(0.1, rel=1e-3)
    assert m["offset_um"]["A"] == pytest.approx((90.0, 10.0), abs=1e-9)
    assert m["offset_um"]["B"] == pytest.approx((30.0, 10.0), abs=1e-9)
    assert m["tilt_urad"] == pytest.approx(((30.0 - 90.0) / (zb - za), 0.0), abs=1e-6)
    assert m["supply_current_A"] == pytest.approx(0.24) and m["power_W"] == pytest.approx(3.0)


def test_rigid_pose_is_the_line_through_both_bearings():
    c, tilt = rigid_pose(np.array([1.0, 2.0]), np.array([3.0, -2.0]), -0.1, 0.3)
    for z, d in ((-0.1, (1.0, 2.0)), (0.3, (3.0, -2.0))):
        np.testing.assert_allclose(c + tilt * z, d, atol=1e-12)
