"""The bearing's supervisor in the whole-rotor kernel (issues 8, 12): C_g and RC switch on and
off ramped (bumpless), and the lift-off logic lifts the rotor off again after a touchdown — no
reset. Each behaviour is shown beside the setting without it, so the tests can fail."""

from __future__ import annotations

import numpy as np
import pytest
from stepping import after_setting, run

from maglev_core.presets import load_preset
from maglev_core.rotor import Simulator

#: where C_g puts each bearing end (µm on x and on y), as in the rotor tour
OFFSET_UM = 60.5


@pytest.fixture(scope="module")
def rotor_values():
    return dict(load_preset("xu2017-rotor").values)


@pytest.mark.parametrize("ramp_s", [0.5, 0.0], ids=["ramped", "step"])
def test_switching_rc_off_while_running(rotor_values, ramp_s):
    """RC off at 200 Hz: ramped (the preset's 0.5 s) it does not touch down; as a step (the rotor
    kernel before the supervisor) RC's share of the DC current drops at once and it does."""
    sim = Simulator(dict(rotor_values, switch_ramp_s=ramp_s))
    tr = after_setting(sim, "enable_rc", False, 1.0, settle_s=0.6)
    if ramp_s:
        assert not tr["contact"].any() and sim.status()["saturated_samples"] == 0
        assert sim.status()["rc_weight"] == 0.0 and not sim.status()["rc_active"]
        sim.set("enable_rc", True)       # and back on, ramped in
        tr = run(sim, 1.0)
        assert not tr["contact"].any() and sim.status()["rc_weight"] == 1.0
    else:
        assert tr["contact"].any()


@pytest.mark.parametrize("name,bad,good", [("gimbal_rate_deg_s", 60.0, 0.0), ("kp", 2.0, 0.4)])
def test_forced_touchdown_then_lift_off_without_reset(rotor_values, name, bad, good):
    sim = Simulator(rotor_values)
    tr = after_setting(sim, name, bad, 0.6)
    assert tr["contact"].any(), "the bad setting should touch down"
    assert not sim.status()["levitating"] or sim.status()["cg_weight"] < 1.0
    sim.set(name, good)
    tr = run(sim, 2.0)
    t = tr["t_s"] - tr["t_s"][0]
    hit = np.flatnonzero(tr["contact"])
    assert not hit.size or t[hit[-1]] < 0.2
    st = sim.status()
    assert st["levitating"] and st["cg_weight"] == 1.0 and st["rc_weight"] == 1.0
    last = slice(-int(0.05 / sim.dt_s), None)
    for k in ("x_a_um", "y_a_um", "x_b_um", "y_b_um"):
        assert np.mean(tr[k][last]) == pytest.approx(OFFSET_UM, abs=3.0), k


def test_without_the_lift_off_logic_c_g_winds_up_and_the_rotor_stays_down(rotor_values):
    sim = Simulator(dict(rotor_values, liftoff_logic=False))
    after_setting(sim, "gimbal_rate_deg_s", 60.0, 0.6)
    tr = after_setting(sim, "gimbal_rate_deg_s", 0.0, 2.0, settle_s=0.0)
    assert tr["contact"][-int(0.2 / sim.dt_s):].any()
