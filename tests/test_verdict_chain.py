"""Issue 8/9: the verdict folds over the declared chain — every enabled block, the notch (fixed
or tracking the speed) included — in plain numpy, and agrees with python-control's loops
(eigenvalues of the full sampled loop) and with the simulation."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from maglev_core.analysis.bearing import frequency, loops, statespace
from maglev_core.analysis.bearing import verdict as V
from maglev_core.analysis.bearing.components import Laws
from maglev_core.bearing import chain
from maglev_core.bearing.scenario import simulated_outcome

FIXED_100 = dict(enable_notch=True, notch_track_order=0.0, notch_hz=100.0, notch_width_hz=40.0, notch_depth_db=20.0)
FIXED_800 = dict(FIXED_100, notch_hz=800.0)
TRACK_1 = dict(enable_notch=True, notch_track_order=1.0, notch_width_hz=40.0, notch_depth_db=20.0)


@pytest.fixture
def base(xu2017):
    return dict(xu2017)


def _sorted(p):
    p = np.asarray(p, dtype=complex)
    return p[np.lexsort((p.imag, p.real))]


@pytest.mark.parametrize("notch", [{}, FIXED_100, TRACK_1, dict(TRACK_1, notch_track_order=2.0)])
@pytest.mark.parametrize("delay", [0, 1])
def test_numpy_loop_matrix_is_python_controls(base, notch, delay):
    """The loop without RC, folded over the chain in numpy (statespace.py), has python-control's
    closed-loop poles (loops.sampled_loop) with and without C_g, with the notch as set."""
    for cg in (True, False):
        v = dict(base, **notch, compute_delay_samples=delay, enable_cg=cg, speed_hz=150.0)
        enabled = chain.enabled(v, off=("rc",))
        ours = np.linalg.eigvals(statespace.closed_loop_matrix(v, enabled, delay))
        ref = loops.sampled_loop(v, enabled, delay=delay).poles()
        np.testing.assert_allclose(_sorted(ours), _sorted(ref), rtol=0, atol=1e-9)


def test_numpy_block_responses_are_frequency_sampled(base):
    """Every block's response from its numpy law (Block.sampled_poly, the plant's modal form)
    equals :func:`frequency.sampled` (python-control's systems), the notch included."""
    v = dict(base, **TRACK_1, speed_hz=170.0, compute_delay_samples=1)
    w = frequency.dense_grid(v, True, per_harmonic=8)
    ref = frequency.sampled(v, w)
    ours = Laws(v, 1).at(np.exp(1j * w / v["sample_rate_hz"]))
    for name in ("px", "pi", "ct", "cg", "fl", "cf"):
        np.testing.assert_allclose(getattr(ours, name), getattr(ref, name), rtol=1e-9, err_msg=name)
    assert set(ours.post) == set(ref.post) == {"notch"}
    np.testing.assert_allclose(ours.post["notch"], ref.post["notch"], rtol=1e-9)
    on = chain.enabled(v)
    np.testing.assert_allclose(ours.l0(on), ref.l0(on), rtol=1e-8)


@pytest.mark.parametrize("notch,kg,speed", [(FIXED_100, 500.0, 200.0), (FIXED_800, 500.0, 200.0),
                                            (TRACK_1, 500.0, 200.0), (TRACK_1, 1200.0, 200.0),
                                            (dict(TRACK_1, notch_track_order=2.0), 500.0, 150.0),
                                            (TRACK_1, 950.0, 400.0)])
def test_count_with_notch_matches_eigenvalues(base, notch, kg, speed):
    """With the notch on, the verdict's count (eigenvalues without RC + argument principle)
    equals the eigenvalue count of the full sampled loop (RC delay line as states)."""
    for delay in (0, 1):
        v = dict(base, **notch, kg=kg, speed_hz=speed, compute_delay_samples=delay)
        lp = V.SampledLoop(v)
        assert "notch" in lp.enabled and lp.name.startswith("PID + C_g + RC + notch")
        if delay == 0:   # the full loop's size, without building it (the locus image's limit)
            assert lp.states == loops.sampled_loop(v, lp.enabled).sys.nstates
        assert lp.count_outside(1.0) == V.full_eigenvalue_count(v), (notch, kg, speed, delay)


def test_slow_modes_and_named_pole_with_notch(base):
    """The slow-mode count on r = e^(−σh) and the named pole are the full loop's, notch on."""
    for notch in (FIXED_800, TRACK_1):
        v = dict(base, **notch)
        lp = V.SampledLoop(v)
        full = loops.sampled_loop(v, lp.enabled).poles()          # the DC mode (z = 1) included
        for sigma in (2.0, 20.0, 60.0):
            r = float(np.exp(-sigma * lp.dt))
            assert lp.count_outside(r) == int(np.sum(np.abs(full) > r)), (notch, sigma)
        p, _ = loops.split_dc_mode(full, True)
        ver = V.linear_verdict(v)
        s = np.log(p[int(np.argmax(np.abs(p)))]) * v["sample_rate_hz"]
        assert ver["pole"]["growth_per_s"] == pytest.approx(s.real, abs=0.05)
        assert ver["pole"]["f_hz"] == pytest.approx(abs(s.imag) / (2 * np.pi), abs=0.05)


@pytest.mark.parametrize("notch,expect", [(FIXED_100, "unstable"), (FIXED_800, "stable"),
                                          (dict(TRACK_1, kg=1200.0), "unstable")])
def test_verdict_with_notch_matches_simulation(base, notch, expect):
    """The simulation does what the verdict of the loop with the notch says. At k_g = 1200 with
    RC the loop settles without the notch, and a 1× tracking notch makes it touch down — the
    verdict sees it because the notch is part of its loop."""
    v = dict(base, **notch)
    ver = V.verdict(v)
    sim = simulated_outcome(v, 1.0)
    assert (ver["level"] == "unstable") == (expect == "unstable"), ver["reason"]
    assert (ver["expect"] == "settles") == (sim["outcome"] == "settles"), (ver, sim)
    if notch.get("kg") == 1200.0:
        off = dict(v, enable_notch=False)
        assert V.verdict(off)["expect"] == "settles" and simulated_outcome(off, 1.0)["outcome"] == "settles"


def test_rc_speed_band_follows_a_tracking_notch(base):
    """The RC speed band is computed for the loop with the notch as set (it follows the speed)."""
    plain = V.rc_speed_bands(base)["bands_hz"]
    tracked = V.rc_speed_bands(dict(base, **TRACK_1))["bands_hz"]
    assert plain != tracked
    for lo, hi in tracked:
        mid = 0.5 * (lo + hi)
        assert V.SampledLoop(dict(base, **TRACK_1), rc=True, speed_hz=mid).count_outside(1.0) == 0


def test_scenario_verdict_needs_no_python_control():
    """`maglev simulate`'s report (the verdict inside run_scenario) does not import python-control."""
    code = ("import sys\n"
            "from maglev_core.presets import load_preset\n"
            "from maglev_core.bearing.scenario import run_scenario\n"
            "v = dict(load_preset('xu2017').values, duration_s=0.15, enable_notch=True)\n"
            "_, rep = run_scenario(v)\n"
            "assert rep['verdict']['loop'] == 'PID + C_g + RC + notch', rep['verdict']\n"
            "assert 'control' not in sys.modules\n"
            "print('ok')\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_bode_view_is_of_the_loop_as_simulated_and_says_when_it_is_unstable(base):
    """The Bode / ISO view takes the verdict's loop (RC held off while C_g is off, under the
    lift-off logic) and carries its level, so the page does not show an ISO zone for an
    unstable loop (the badge says unstable at 40 Hz with the paper's gains)."""
    from maglev_core.analysis.bearing.bode import bode_view

    held = bode_view(dict(base, enable_cg=False))
    assert held["loop"] == "PID" and V.linear_verdict(dict(base, enable_cg=False))["loop"] == "PID"
    slow = bode_view(dict(base, speed_hz=40.0))
    assert slow["verdict_level"] == V.linear_verdict(dict(base, speed_hz=40.0))["level"] == "unstable"
    assert bode_view(base)["verdict_level"] == "stable"
    notch = bode_view(dict(base, **TRACK_1))
    assert notch["loop"] == V.linear_verdict(dict(base, **TRACK_1))["loop"] == "PID + C_g + RC + notch"
