"""The live figures beside the plots (app/views.py, view_table.py, view_rotor.py): each event's
figures are its own, a flag says what happens now, and no code name is on the page."""

from __future__ import annotations

import re

import pytest

viser = pytest.importorskip("viser")

from servers import unstarted_dashboard  # noqa: E402

from app.view_base import SaturationWatch, _status_flags  # noqa: E402


def watch(d, seconds: float) -> None:
    run = d.runs[d.sim.active]
    t0 = run.sim.t_s
    while run.sim.t_s - t0 < seconds - 1e-9:
        d.sim.tick(min(0.2, seconds - (run.sim.t_s - t0) + 1e-6))


def figures(d, name: str) -> str:
    run, view = d.runs[name], d.views[name]
    w = run.buffer.latest(int(round(0.2 / run.sim.dt_s)))
    return view._figures(run.buffer, w, run.sim.status())


def row(text: str, what: str) -> float:
    m = re.search(rf"\| {re.escape(what)} \| (−?[\d.]+) ", text)
    assert m, (what, text)
    return float(m.group(1).replace("−", "-"))


def test_a_push_after_a_step_does_not_change_the_step_figures():
    """The tour's lift-off then push: the step's overshoot stays the lift-off's ≈ 5 % (it read
    15.6 % once the push was in its window), the push's final error is in µm, not "7.64e−05 mm"."""
    with unstarted_dashboard("hu2009") as d:
        d.sim.command("system", "table")
        d.sim.tick(0.0)
        watch(d, 0.2)
        assert "levitating at the lowered set-point" in figures(d, "table")
        d.sim.trigger("table", "step")
        d.sim.tick(0.0)
        watch(d, 1.0)
        before = figures(d, "table")
        d.sim.trigger("table", "push")
        d.sim.tick(0.0)
        watch(d, 1.0)
        after = figures(d, "table")
        assert 3.0 < row(before, "step: overshoot") < 7.0, before
        for what in ("step: overshoot", "step: rise 10–90 %", "step: settling 2 %"):
            assert row(after, what) == row(before, what), (what, before, after)
        assert 0.15 < row(after, "push: peak") < 0.25
        assert re.search(r"\| push: final error \| −?[\d.]+ µm \|", after), after
        assert "e−" not in after and "maglev_core" not in after
        d.sim.trigger("table", "step")               # back down to the lowered set-point
        d.sim.tick(0.0)
        watch(d, 1.0)
        assert "back at the lowered set-point: press **step**" in figures(d, "table")
        d.sim.command("reset")                       # the tour's "fuzzy or fixed PID": reset, then step
        d.sim.trigger("table", "step")
        d.sim.tick(0.0)
        watch(d, 1.0)
        again = figures(d, "table")                  # the lift-off again (read 0 % and 100 % error)
        assert row(again, "step: overshoot") == row(before, "step: overshoot"), again


def test_the_saturation_flag_is_about_now_not_the_whole_run():
    """The bearing's status keeps ``saturated`` from its first saturated sample until a reset;
    the figures said "amplifier saturated" long after the current was back at 0.03 A p-p."""
    watch_ = SaturationWatch()
    assert not watch_({"saturated": False, "saturated_samples": 0})
    assert watch_({"saturated": True, "saturated_samples": 40})
    assert not watch_({"saturated": True, "saturated_samples": 40})       # nothing new since
    assert watch_({"saturated": True, "saturated_samples": 41})
    assert watch_({"saturated": True, "saturated_samples": 5})            # after a reset
    assert "current limit" in _status_flags({}, saturating=True)
    assert "saturated" not in _status_flags({"saturated": True, "saturated_samples": 9})


def test_no_code_name_in_the_figures_and_badges():
    with unstarted_dashboard() as d:
        watch(d, 0.3)
        view = d.views["bearing"]
        run = d.runs["bearing"]
        text = view._figures(run.buffer.latest(int(round(0.1 / run.sim.dt_s))), run.sim.status())
        assert "maglev_core" not in text and "Last 50 ms" in text, text
        view.stability._badge({}, False, run.values)
        assert "maglev_core" not in view.stability.badge.content


def test_the_status_line_says_touched_down_once():
    """After a touchdown the status line read "EARLIER Touchdown earlier: touched down for …"."""
    with unstarted_dashboard() as d:
        watch(d, 0.1)
        run = d.runs["bearing"]
        banner = d.banners["bearing"]
        t, dt = run.sim.t_s, run.sim.dt_s
        banner.update(t, {"touchdown_samples": 0, "saturated_samples": 0}, dt)
        banner.update(t + 0.01, {"touchdown_samples": 10, "saturated_samples": 0}, dt)
        banner.update(t + 0.02, {"touchdown_samples": 10, "saturated_samples": 0}, dt)
        text = d._status_text(d.sim.state())
        assert "Touched down for 0.5 ms" in text and "levitating again" in text, text
        assert text.lower().count("touch") == 1, text
