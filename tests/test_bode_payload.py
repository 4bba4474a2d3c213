"""Bode / ISO view numbers (maglev_core.analysis.bode) and the table's payload limit."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev_core.bearing import chain
from maglev_core.presets import load_preset

pytest.importorskip("control")

from maglev_core.analysis.bearing import frequency  # noqa: E402
from maglev_core.analysis.bearing.bode import bode_view  # noqa: E402
from maglev_core.analysis.common import from_loop_response  # noqa: E402
from maglev_core.table.payload import liftoff_payload_kg, max_payload_kg  # noqa: E402


@pytest.mark.parametrize("change", [{}, {"kp": 0.8}, {"enable_rc": False}, {"enable_cg": False, "enable_rc": False}])
def test_fast_margins_agree_with_python_control(change):
    v = {**load_preset("xu2017").values, **change}
    got = bode_view(v)["margins"]
    w = frequency.dense_grid(v, True, w_min=2 * math.pi * 0.5)
    comp = frequency.sampled(v, w)
    ref = from_loop_response(w, comp.loop(chain.enabled(v), v["krc"]), comp.dt)
    assert got["iso_zone"] == ref["iso_zone"]
    for k in ("gain_db", "gain_lower_db", "phase_deg", "sensitivity_peak_db"):
        assert got[k] == pytest.approx(ref[k], abs=0.01), k
    for k in ("gain_f_hz", "gain_lower_f_hz", "phase_f_hz"):
        assert got[k] == pytest.approx(ref[k], rel=1e-3), k


def test_bode_view_changes_with_kp_and_is_finite():
    v = load_preset("xu2017").values
    a, b = bode_view(v), bode_view({**v, "kp": 0.8})
    for r in (a, b):
        for k in ("f_hz", "mag_db", "phase_deg", "sens_db"):
            assert np.all(np.isfinite(r[k])) and len(r[k]) > 100
        assert np.all(np.diff(r["f_hz"]) > 0)
    assert max(b["sens_db"]) > max(a["sens_db"]) + 5     # kp 0.8 is close to the edge: zone D
    assert b["margins"]["iso_zone"] == "D"


def test_payload_limit_separates_lift_off_from_touchdown():
    from maglev_core.table import run_scenario

    v = load_preset("hu2009").values
    lift, hold = liftoff_payload_kg(v), max_payload_kg(v)
    assert 0 < lift < hold
    _, ok = run_scenario({**v, "payload_kg": round(0.5 * lift, 2)}, 1.0)
    _, heavy = run_scenario({**v, "payload_kg": round(1.1 * lift, 2)}, 1.0)
    assert not ok["touchdown"] and heavy["touchdown"]
    assert max_payload_kg({**v, "current_limit_A": 0.01}) < 1.0 < hold


class _Worker:
    """The analysis worker as the panel sees it: its newest ``bode`` result."""

    def __init__(self, data):
        from app.analysis_worker import Result

        self.result = Result(kind="bode", data=data, error=None, values_key=("k",), seconds=0.01, done_at=0.0)

    def snapshot(self, system):
        return {"bode": self.result}, False


def test_bode_panel_marks_the_margins_on_the_curves_and_wraps_the_phase():
    """The margins are marked where they are read (a dot on |L| at each phase crossing, on the
    phase at the gain crossover, on |S| at its peak), at the values the table states; the phase
    lies in (−360°, 0°] (unwrapped it fell to −15 000° through the RC delay and the −180° line was lost)."""
    import viser

    from app.bode_panel import BodePanel

    d = bode_view(load_preset("xu2017").values)
    m = d["margins"]
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        panel = BodePanel(server.gui, server.gui.add_folder("bode"), _Worker(d))
        assert panel.update()
        f, mag, zero, g_up, g_lo = panel.mag.handle.data
        f_p, phase, minus180, pm = panel.phase.handle.data
        f_s, sens, *zones, peak = panel.sens.handle.data
        assert np.all(phase <= 0) and np.all(phase > -360) and np.all(minus180 == -180)
        assert np.min(d["phase_deg"]) < -1000          # what the view had to wrap
        for fx, marker, f_hz, value in ((f, g_up, m["gain_f_hz"], -m["gain_db"]),
                                        (f, g_lo, m["gain_lower_f_hz"], -m["gain_lower_db"]),
                                        (f_p, pm, m["phase_f_hz"], -180 + m["phase_deg"]),
                                        (f_s, peak, m["sensitivity_peak_f_hz"], m["sensitivity_peak_db"])):
            (j,) = np.flatnonzero(np.isfinite(marker))   # one dot per margin
            assert fx[j] == pytest.approx(f_hz) and marker[j] == pytest.approx(value, abs=0.5)
        assert np.all(np.diff(f) >= 0) and np.all(np.isfinite(mag)) and np.all(np.isfinite(phase))
    finally:
        server.stop()


def test_an_unstable_loop_shows_no_margins_and_no_zone():
    """At k_p = 0.1 the rotor sits on its backup bearing; the page listed "phase margin 73.5°" and
    a |S| peak of 4.79 dB (zone A) beside "the margins do not apply"."""
    import viser

    from app.bode_panel import BodePanel

    d = bode_view({**load_preset("xu2017").values, "kp": 0.1})
    assert d["verdict_level"] == "unstable"
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        panel = BodePanel(server.gui, server.gui.add_folder("bode"), _Worker(d))
        assert panel.update()
        text = panel.text.content
        assert "unstable" in text and "phase margin" not in text and "zone A" not in text, text
        *_, g_up, g_lo = panel.mag.handle.data
        assert not np.isfinite(g_up).any() and not np.isfinite(g_lo).any() and not np.isfinite(panel.sens.handle.data[-1]).any()
        assert np.isfinite(panel.mag.handle.data[1]).all()          # the open loop's curve is still drawn
    finally:
        server.stop()


def test_bode_frequency_axis_ticks_only_decades_in_both_looks():
    """The log frequency axis: a tick and label at each decade (uPlot's own log axis drew a comb
    of 2…9 minor ticks), by the spectrum's decade_axis, over the decades around the curves."""
    import math

    import viser

    from app.bode_panel import BodePanel
    from app.plots import decade_axis

    d = bode_view(load_preset("xu2017").values)
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        panel = BodePanel(server.gui, server.gui.add_folder("bode"), _Worker(d))
        assert panel.update()
        k1 = math.ceil(math.log10(d["f_hz"][-1]) - 1e-9)
        for big in (False, True):
            panel.style(big)
            for c in panel.charts:
                x, y = c.handle.axes[:2]    # (the |S| chart has a third: its zone labels)
                assert x["splits"] == tuple(10.0 ** k for k in range(0, k1 + 1))
                assert x["values"][0] == "1" and "" not in x["values"]
                assert {k: x[k] for k in ("splits", "values")} == decade_axis(1.0, 10.0 ** k1)
                assert c.handle.scales["x"]["range"] == (1.0, 10.0 ** k1)
                assert x.get("font", "").startswith("16px") == big
            assert panel.phase.handle.axes[1]["splits"] == (-360.0, -270.0, -180.0, -90.0, 0.0)
    finally:
        server.stop()


def test_sensitivity_axis_10_db_ticks_from_minus_20_and_room_above_the_peak():
    """Issue 22 point 6: the |S| chart's fixed ticks (every 10 dB, one between 0 and 20 dB) and
    its top 2 dB above the peak at least (the peak's dot is not drawn over the title)."""
    from app.bode_panel import sens_axis

    (lo, hi), ticks = sens_axis(13.2)
    assert ticks == (-20.0, -10.0, 0.0, 10.0, 20.0) and lo < -20.0 and hi > 20.0
    (lo, hi), ticks = sens_axis(19.0)
    assert ticks[-1] == 30.0 and hi > 30.0
    assert sens_axis(float("nan"))[1][-1] == 20.0
