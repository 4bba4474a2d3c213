"""The page and the sim thread, one way (issue 9): named requests on one queue, one route for
values to reach the analysis, the page told what happened and never asked."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
from servers import unstarted_dashboard  # noqa: E402

from app.request_queue import Kind  # noqa: E402
from app.sim_thread import Happened  # noqa: E402


@pytest.fixture(scope="module")
def dash():
    with unstarted_dashboard() as d:
        yield d


def test_values_reach_the_analysis_by_one_route_once_per_change(dash):
    offered = []
    dash.sim.analyse = lambda system, values: offered.append((system, values["kp"]))
    dash.sim.command("paper_values")
    for _ in range(3):
        dash.sim.tick(0.02)
    assert offered == [("bearing", 0.4)]              # the reset's values, once (not every frame)
    dash.sim.set_param("bearing", "kp", 0.5)
    dash.sim.set_param("bearing", "kp", 0.55)          # two changes in one tick: the newest, once
    for _ in range(3):
        dash.sim.tick(0.02)
    assert offered == [("bearing", 0.4), ("bearing", 0.55)]
    dash.sim.set_param("bearing", "kp", 0.55)          # no change: nothing offered
    dash.sim.tick(0.02)
    assert len(offered) == 2
    dash.sim.command("paper_values")
    dash.sim.tick(0.02)
    assert offered[-1] == ("bearing", 0.4)


def test_the_page_is_told_and_page_requests_go_to_it(dash):
    seen = []
    real = dash.changed
    dash.changed = lambda event, state: (seen.append(event.what), real(event, state))
    try:
        dash.sim.command(Kind.RESET)
        dash.sim.command(Kind.WINDOW, 1.0)
        dash.sim.tick(0.02)
    finally:
        del dash.changed
    assert Happened.VALUES in seen
    assert dash.settings["bearing"].window_s == 1.0
    dash.sim.command(Kind.WINDOW, 0.05)
    dash.sim.tick(0.02)
    assert dash.settings["bearing"].window_s == 0.05


def test_every_request_kind_has_one_handler(dash):
    from app.request_queue import PAGE_KINDS

    assert set(dash._handlers) == PAGE_KINDS
    assert not (set(dash.sim._handlers) & PAGE_KINDS)
    assert set(dash.sim._handlers) | PAGE_KINDS == set(Kind)
