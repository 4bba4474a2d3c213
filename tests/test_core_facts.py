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

    from app.sim_thread import COMMANDS, VIEW_SETTINGS, SimThread

    thread = SimThread.__new__(SimThread)          # the check happens before anything is queued
    with pytest.raises(ValueError, match="unknown request 'view_setting'"):
        thread.command("view_setting", 1)
    assert "reset" in COMMANDS and "window" in VIEW_SETTINGS
