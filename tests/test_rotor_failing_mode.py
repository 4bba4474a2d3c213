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
    """With RC in the loop the caption names the RC-loop pole; the dashboard's RC guard holds RC
    off at this speed, and then the loop as it runs (without RC) is the one described."""
    pytest.importorskip("viser")
    from app import campbell_job
    from app.campbell_panel import caption

    v = dict(load_preset("xu2017-rotor").values, enable_cross=False, speed_hz=170.0)
    d = campbell_job.rotor_campbell(v)
    assert d["rc_held_off"] and "RC HELD OFF" in caption(d, 1.0)
    assert "unstable mode conical backward whirl 33.4 Hz" in caption(d, 1.0)      # RC off: that loop's
    with_rc = dict(d, rc_held_off=None, at_speed=campbell.modes_at(v, 170.0))     # as switched, unguarded
    text = caption(with_rc, 1.0)
    assert "unstable mode RC-loop conical forward whirl 331.7 Hz" in text
    assert "backward" not in text.split("  \n")[0]


def test_modes_are_tracked_across_speeds_and_keep_their_labels_at_crossings():
    """PID + C_g + velocity cross-feedback (c_v 0.6, no displacement cross-feedback: k_d = 0) without
    RC on the 31-speed grid: the upper backward conical whirl falls from 107 Hz through the
    cylindrical pair at 44.3 Hz (near 330 Hz); tracked by MAC it stays one track, backward conical at
    every speed, and the cylindrical tracks stay at 44.3 Hz."""
    v = dict(load_preset("xu2017-rotor").values, enable_rc=False, enable_cross=True, cross_disp_gain_Nm_s_per_rad=0.0)
    camp = campbell.campbell(v)
    tracks: dict[int, list] = {}
    for row in camp["rows"]:
        for m in row["modes"]:
            tracks.setdefault(m["track"], []).append((row["speed_hz"], m))
    assert camp["tracks"] == len(tracks)
    cyl = [t for t in tracks.values() if t[0][1]["shape"] == "cylindrical"]
    assert len(cyl) == 2 and all(len(t) == 31 and all(abs(m["freq_hz"] - 44.34) < 0.1 for _, m in t) for t in cyl)
    crossing = [t for t in tracks.values() if len(t) == 31 and all(
        (m["shape"], m["whirl"]) == ("conical", "backward") for _, m in t) and t[0][1]["freq_hz"] > 100.0]
    assert len(crossing) == 1
    freqs = [m["freq_hz"] for _, m in crossing[0]]
    assert freqs[-1] < 44.3 < min(freqs[:20])             # it crosses the cylindrical pair
    assert max(abs(a - b) for a, b in zip(freqs[6:], freqs[7:])) < 3.0   # and stays on its branch (from 80 Hz)
    assert all("_vec" not in m for row in camp["rows"] for m in row["modes"])


def test_a_misclassified_point_takes_its_tracks_label():
    """Synthetic: three speeds of a forward conical mode whose middle point was classified
    backward (as a near-degenerate crossing can): the MAC track keeps it and relabels it."""
    fwd = np.array([0, 0, 1, -1j]) / np.sqrt(2)
    other = np.array([1, 1j, 0, 0]) / np.sqrt(2)
    rows = [{"modes": [{"shape": "conical", "whirl": w, "freq_hz": f, "_vec": fwd.copy()},
                       {"shape": "cylindrical", "whirl": "forward", "freq_hz": 44.0, "_vec": other.copy()}]}
            for w, f in (("forward", 100.0), ("backward", 101.0), ("forward", 102.0))]
    assert campbell.track_modes(rows) == 2
    mid = rows[1]["modes"][0]
    assert mid["whirl"] == "forward" and mid["label_from_track"] and mid["track"] == rows[0]["modes"][0]["track"]
    assert campbell.mac(fwd, np.conj(fwd) * np.array([1, 1, 1, 1])) < 1.0
