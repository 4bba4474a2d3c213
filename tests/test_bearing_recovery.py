"""Issue 8: the bearing recovers like a real AMB controller. With the lift-off logic (anti-windup
and a touchdown/levitation state machine), bad gains that touch down are followed, once the
gains are good again, by a lift-off and settling within 1 s — no reset. Switching C_g off while
running ramps its contribution out and does not touch down. The banner clears."""

from __future__ import annotations

import numpy as np
import pytest
from stepping import after_setting, run

from app.event_banner import CLEAR_AFTER_S, EventBanner
from maglev_core.bearing.simulator import Simulator
from maglev_core.presets import load_preset

#: radial zero-power offset √2 × 60.5 µm (C_g on): where the rotor settles
OFFSET_UM = 85.6


@pytest.fixture()
def paper():
    return dict(load_preset("xu2017").values)




def recovery_s(tr: dict) -> tuple[float, float]:
    """(time of the last contact, time after which the radius stays within 15 µm of the
    offset), both from the start of ``tr``."""
    t = tr["t_s"] - tr["t_s"][0]
    r = np.hypot(tr["x_um"], tr["y_um"])
    hit = np.flatnonzero(tr["contact"] > 0)
    off = np.flatnonzero(np.abs(r - OFFSET_UM) > 15.0)
    return (float(t[hit[-1]]) if hit.size else 0.0), (float(t[off[-1]]) if off.size else 0.0)


@pytest.mark.parametrize("name,bad,good", [("kp", 2.0, 0.4), ("kg", 3000.0, 500.0)])
def test_bad_gains_touch_down_then_lift_off_and_settle_within_1_s(paper, name, bad, good):
    sim = Simulator(paper)
    tr = after_setting(sim, name, bad, 1.0)
    assert tr["contact"].any(), "the bad gains should touch down"
    sim.set(name, good)
    tr = run(sim, 1.5)
    last_contact, settled = recovery_s(tr)
    assert last_contact < 1.0 and settled < 1.0, (last_contact, settled)
    st = sim.status()
    assert st["levitating"] and st["cg_weight"] == 1.0 and st["rc_weight"] == 1.0


def test_without_the_lift_off_logic_the_rotor_stays_down(paper):
    """The logic is switchable; off, the wound-up integrators keep the rotor on the backup
    bearing after kp returns (the behaviour issue 8 reported)."""
    sim = Simulator(dict(paper, liftoff_logic=False))
    after_setting(sim, "kp", 2.0, 1.0)
    tr = after_setting(sim, "kp", 0.4, 1.5, settle_s=0.0)
    assert tr["contact"][-int(0.2 / sim.dt_s):].any()


def test_unticking_cg_at_paper_values_does_not_touch_down(paper):
    sim = Simulator(paper)
    tr = after_setting(sim, "enable_cg", False, 3.0)            # RC needs C_g: it ramps out with it
    assert not tr["contact"].any() and sim.status()["saturated_samples"] == 0
    r = np.hypot(tr["x_um"], tr["y_um"])
    assert r.max() < 0.7 * paper["clearance_um"]
    assert np.mean(r[-2000:]) < 10.0                 # PID only: centred
    assert sim.status()["rc_weight"] == 0.0
    sim.set("enable_cg", True)             # and back on: RC returns with it
    tr = run(sim, 3.0)
    assert not tr["contact"].any()
    assert np.mean(np.hypot(tr["x_um"], tr["y_um"])[-2000:]) == pytest.approx(OFFSET_UM, abs=3.0)


def test_switching_rc_while_running_is_bumpless(paper):
    sim = Simulator(paper)
    run(sim, 0.5)
    for on in (False, True):
        sim.set("enable_rc", on)
        tr = run(sim, 1.5)
        assert not tr["contact"].any()
        assert np.hypot(tr["x_um"], tr["y_um"]).max() < 0.7 * paper["clearance_um"]


def test_banner_clears_after_lift_off(paper):
    sim = Simulator(paper)
    banner = EventBanner()
    frame = 1 / 30

    def frames(seconds):
        lines = []
        for _ in range(int(round(seconds / frame))):
            sim.advance(int(round(frame / sim.dt_s)))
            banner.update(sim.t_s, sim.status(), sim.dt_s)
            lines.append(banner.lines(sim.dt_s))
        return lines

    frames(0.3)
    sim.set("kp", 2.0)
    seen = frames(1.0)
    assert any(kind == "now" and "in contact" in text for ls in seen for kind, text in ls)
    sim.set("kp", 0.4)
    seen = frames(1.0)
    past = [text for ls in seen for kind, text in ls if kind == "past" and text.startswith("touched down")]
    assert past and "levitating again" in past[-1] and " s at t = " in past[-1]
    seen = frames(CLEAR_AFTER_S + 0.5)
    assert not any(text.startswith(("touched down", "in contact")) for _, text in seen[-1])
