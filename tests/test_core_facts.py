"""Facts maglev_core owns and the dashboard only shows (issue 9): analysis cache keys from the
chain's declared parameters, the table's badge, the speed range of the bands text."""

from __future__ import annotations

from app.stability import cache_key
from app.stability_panel import bands_text
from maglev_core.analysis.table.badge import table_badge
from maglev_core.bearing import chain
from maglev_core.bearing.params import SPACE
from maglev_core.presets import load_preset


def test_cache_keys_follow_what_each_job_reads(xu2017):
    def changes(kind, name, value):
        return cache_key(kind, xu2017) != cache_key(kind, {**xu2017, name: value})

    for kind in ("badge", "locus", "bands", "kg_range"):
        assert not changes(kind, "unbalance_um", 7.0)          # disturbance: not in the linear loop
        assert not changes(kind, "clearance_um", 300.0)        # backup bearing: neither
        assert changes(kind, "kp", 0.5) and changes(kind, "notch_depth_db", 30.0)
    assert changes("badge", "krc", 0.5) and changes("locus", "krc", 0.5)   # issue 8: the locus is for the loop as simulated (RC on)
    assert changes("badge", "speed_hz", 150.0) and not changes("bands", "speed_hz", 150.0)
    assert changes("locus", "kg", 600.0) and not changes("kg_range", "kg", 600.0)
    assert chain.linear_params() <= set(SPACE.names)


def test_table_badge_levels():
    v = dict(load_preset("hu2009").values)
    assert table_badge(v)["level"] == "stable"
    bad = table_badge({**v, "kd_z": 0.0, "kp_z": 20.0})
    assert bad["axes"]["z"]["level"] == "unstable" and bad["level"] == "unstable"


def test_bands_text_names_the_speed_range():
    p = SPACE["speed_hz"]
    assert bands_text([]) == f"no rotor speed ({p.low:g}–{p.high:g} Hz)"


def test_an_unknown_dashboard_request_is_an_error():
    import pytest

    from app.request_queue import PAGE_KINDS, Kind, Request, RequestQueue

    q = RequestQueue({"bearing": SPACE})
    with pytest.raises(ValueError, match="unknown request 'view_setting'"):
        q.command("view_setting", 1)
    with pytest.raises(TypeError):
        q.put(("cmd", None, "reset", None))               # a tuple is not a request
    with pytest.raises(TypeError):
        Request("reset")                                   # nor is a bare name
    with pytest.raises(ValueError, match="needs a system"):
        q.command("set", 1.0)
    assert q.take() is None                                # nothing was queued by the refusals
    q.command("reset")
    q.set_param("bearing", "kp", "0.5")
    r1, r2 = q.take(), q.take()
    assert r1.kind is Kind.RESET and (r2.kind, r2.system, r2.name, r2.value) == (Kind.SET, "bearing", "kp", 0.5)
    assert Kind.WINDOW in PAGE_KINDS and Kind.RESET not in PAGE_KINDS


def test_bearing_live_figures_are_the_reports_window_metrics(xu2017):
    """The dashboard's figures (last 50 ms) are maglev_core's window metrics of those samples."""
    import numpy as np

    from maglev_core.bearing.scenario import WINDOW_S, live_metrics, orbit_metrics, window_metrics
    from maglev_core.bearing.simulator import Simulator

    sim = Simulator(xu2017)
    tr = sim.advance(int(round(0.08 / sim.dt_s)))
    m = live_metrics(tr)
    n = int(round(WINDOW_S / sim.dt_s))
    last = {k: v[-n:] for k, v in tr.items()}
    assert m["pp_current_A"] == float(np.max(last["ix_A"]) - np.min(last["ix_A"]))
    assert m["offset_y_um"] == float(np.mean(last["y_um"])) and m["offset_um"] == m["offset_x_um"]
    t = tr["t_s"]
    assert m == {**window_metrics(tr, float(t[-n]), float(t[-1]) + 1e-9),
                 **orbit_metrics(tr, float(t[-n]), float(t[-1]) + 1e-9)}


def test_table_push_figures_and_step_target_are_the_models():
    import numpy as np

    from maglev_core.table.scenario import RECOVERY_BAND_MM, push_figures
    from maglev_core.table.simulator import Simulator

    v = dict(load_preset("hu2009").values)
    sim = Simulator(v)
    assert sim.step_target_m(-v["step_mm"] * 1e-3) == 0.0 and sim.step_target_m(0.0) == -v["step_mm"] * 1e-3
    t = np.linspace(0.0, 1.0, 1001)
    err = np.where(t < 0.5, 0.0, 0.1 * np.exp(-(t - 0.5) * 20))
    f = push_figures(t, err, np.zeros_like(t), 0.5)
    assert abs(f["peak_mm"] - 0.1) < 1e-12
    assert abs(f["recovery_time_s"] - np.log(0.1 / RECOVERY_BAND_MM) / 20) < 2e-3
