"""The RC guard in the dashboard's rotor (issue 24 point 4): the Campbell job decides with
``rotor.rc_guard`` (as the CLI scenarios), the page says RC is held off and why, and the rotor
view passes the decision to the live simulator (``Simulator.hold_rc``)."""

from __future__ import annotations

import time

import pytest

pytest.importorskip("viser")

from app import campbell_job  # noqa: E402
from app.analysis_worker import Result  # noqa: E402
from app.campbell_panel import caption, rc_decision  # noqa: E402
from app.stability import cache_key  # noqa: E402
from app.view_rotor import RotorView  # noqa: E402
from maglev_core.presets import load_preset  # noqa: E402


@pytest.fixture(scope="module")
def outside():
    """The preset at 100 Hz: RC switched on, outside its 144.4–286.1 Hz band."""
    v = dict(load_preset("xu2017-rotor").values, speed_hz=100.0)
    return v, campbell_job.rotor_campbell(v)


def test_the_job_decides_and_the_caption_says_why(outside):
    v, d = outside
    assert d["rc_held_off"].startswith("RC held off at 100 Hz") and "144.4–286.1 Hz" in d["rc_held_off"]
    assert d["at_speed"]["stable"] and not d["at_speed"]["rc"]      # the loop as it runs: without RC
    text = caption(d, 1.0)
    assert "RC HELD OFF" in text and "stable only for 144.4–286.1 Hz" in text
    inside = campbell_job.rotor_campbell(dict(v, speed_hz=200.0))
    assert inside["rc_held_off"] is None and "RC HELD OFF" not in caption(inside, 1.0)


class _Worker:
    def __init__(self, results):
        self.results = results

    def snapshot(self, system):
        return self.results, False


class _Panel:
    system = "rotor"

    def __init__(self, results):
        self.worker = _Worker(results)

    def _fresh(self, results, kind, values):
        r = results.get(kind)
        return r if r is not None and r.values_key == cache_key(kind, values) else None


class _Sim:
    def __init__(self):
        self.held, self.calls = None, []

    def status(self):
        return {"rc_held_off": self.held}

    def hold_rc(self, reason):
        self.calls.append(reason)
        self.held = reason


class _Run:
    def __init__(self, values):
        self.values = values


def test_the_view_holds_the_live_rotor_only_on_a_result_for_its_values(outside):
    v, d = outside
    result = Result("campbell", d, None, cache_key("campbell", v), 1.0, time.monotonic())
    view = RotorView.__new__(RotorView)           # only _guard_rc's collaborators
    sim = _Sim()
    view.stability = _Panel({"campbell": result})
    view._guard_rc(_Run(dict(v, speed_hz=200.0)), sim)     # the result is for 100 Hz: no decision yet
    assert sim.calls == [] and rc_decision(view.stability, dict(v, speed_hz=200.0)) == (False, None)
    view._guard_rc(_Run(v), sim)
    assert sim.calls == [d["rc_held_off"]]
    view._guard_rc(_Run(v), sim)                  # unchanged: not queued again
    assert len(sim.calls) == 1
    inside = dict(v, speed_hz=200.0)
    view.stability = _Panel({"campbell": Result("campbell", dict(d, rc_held_off=None), None,
                                                cache_key("campbell", inside), 1.0, time.monotonic())})
    view._guard_rc(_Run(inside), sim)             # back inside the band: released
    assert sim.calls[-1] is None
