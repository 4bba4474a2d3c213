"""The Campbell diagram names the failing mode of the loop as switched (issue 24 point 3).

With RC on and no cross-feedback, 170 Hz (below RC's 187–357 Hz band on the steel rotor): the
loop without RC has a growing backward conical whirl (33 Hz, +37 /s), but that loop is not the
one running. The loop with RC grows through its RC-loop pole, the forward conical whirl at
331.7 Hz (+4.0 /s) — the simulation grows at that rate and frequency. That pole is the mode named
(``failing_mode``, the dashboard's caption); the RC-off modes are marked ``in_loop: False``.
(The issue's case, 300 Hz on the scaled drawing's J_p/J_t 0.90 where this pole was at 297 Hz, is
stable on this rotor: 300 Hz lies inside RC's band.)"""

from __future__ import annotations

import numpy as np
import pytest

from maglev_core.analysis.rotor import campbell
from maglev_core.presets import load_preset
from maglev_core.rotor import Simulator
from maglev_core.rotor import kernel as K


@pytest.fixture(scope="module")
def q():
    return dict(load_preset("xu2017-rotor").values, enable_cross=False, speed_hz=170.0, couple_unbalance_urad=0.0,
                unbalance_um=0.0, runout1_um=0.0, runout2_um=0.0, runout3_um=0.0, warmup_s=0.0, enable_at_s=0.0)


def test_the_named_mode_is_the_rc_loop_pole_not_the_rc_off_whirl(q):
    row = campbell.modes_at(q, 170.0)
    assert row["rc"] and not row["stable"]
    named = row["failing_mode"]
    assert named["source"] == "RC loop" and (named["shape"], named["whirl"]) == ("conical", "forward")
    assert named["freq_hz"] == pytest.approx(331.7, abs=0.5) and named["growth_per_s"] == pytest.approx(4.0, abs=0.3)
    rc_off = [m for m in row["modes"] if m["source"] != "RC loop"]
    assert rc_off and all(m["in_loop"] is False for m in rc_off)
    grows_without_rc = max(rc_off, key=lambda m: m["growth_per_s"])
    assert grows_without_rc["whirl"] == "backward" and grows_without_rc["growth_per_s"] > 20.0   # not the cause
    # without RC the same speed names the RC-off loop's whirl (that loop is then the one running)
    off = campbell.modes_at(dict(q, enable_rc=False), 170.0)
    assert off["failing_mode"]["whirl"] == "backward" and "in_loop" not in off["failing_mode"]


def test_the_simulation_grows_the_named_mode(q):
    """A 1 µm tilt kick: the tilt grows at the named pole's rate and frequency, not the RC-off whirl's."""
    sim = Simulator(q)
    sim.advance(20000)
    sim._st[K.PX] += 1e-6
    tr = sim.advance(30000)
    tilt = tr["x_b_um"] - tr["x_a_um"]
    dt = sim.dt_s
    seg = tilt[-8000:]
    f = np.fft.rfftfreq(seg.size, dt)
    spec = np.abs(np.fft.rfft((seg - seg.mean()) * np.hanning(seg.size)))
    assert f[5 + np.argmax(spec[5:])] == pytest.approx(331.7, abs=3.0)
    n = 1000
    env = np.array([np.ptp(tilt[i:i + n]) for i in range(0, tilt.size - n + 1, n)])
    t = np.arange(env.size) * n * dt
    assert np.polyfit(t[10:], np.log(env[10:]), 1)[0] == pytest.approx(4.0, abs=0.5)
    assert not tr["contact"].any()


def test_the_caption_names_it():
    pytest.importorskip("viser")
    from app import campbell_job
    from app.campbell_panel import caption

    v = dict(load_preset("xu2017-rotor").values, enable_cross=False, speed_hz=170.0)
    text = caption(campbell_job.rotor_campbell(v), 1.0)
    assert "unstable mode RC-loop conical forward whirl 331.7 Hz" in text
    assert "backward" not in text.split("  \n")[0]
