"""The dashboard's parameter map (issue 13), server side with the sim thread ticked by hand:
the map is computed in the worker process, every point is the scenario run of those values,
the current point is marked and follows the inputs, and "go to the best point" / "go to point
(i, j)" set the values through the parameter inputs."""

from __future__ import annotations

import numpy as np
import pytest

viser = pytest.importorskip("viser")

from servers import tick_until, unstarted_dashboard  # noqa: E402

from app import map_panel  # noqa: E402
from maglev_core.sweep import engine  # noqa: E402


@pytest.fixture(scope="module")
def dash():
    with unstarted_dashboard() as d:
        yield d


def ring_centre(img: np.ndarray) -> tuple[float, float]:
    """Centre of the current point's ring: the mean position of its white pixels not on a cell frame."""
    white = np.all(img == 255, axis=2)
    rr, cc = np.nonzero(white)
    return float(np.mean(rr)), float(np.mean(cc))


def test_map_marks_the_current_point_and_goes_to_points(dash):
    m = dash.map
    m.n = 5                                    # 25 runs: the behaviour, not the speed (benchmarks/)
    m.folder.expand_by_default = True
    m.metric.value = "supply power at the end [W]"
    m.compute_button.value = True              # a click, as the browser sends it
    assert tick_until(dash, lambda: m.worker.result is not None and m._shown_serial == m.worker.serial), \
        m.text.content
    res = m.worker.result
    run = dash.runs["bearing"]
    assert (res.x_name, res.y_name) == ("kg", "krc") and res.shape == (5, 5)
    assert res.xs[0] == pytest.approx(0.5 * run.values["kg"]) and res.xs[-1] == pytest.approx(1.5 * run.values["kg"])
    # a map point is the scenario run of its values (the same floats)
    single = engine.run_point("bearing", {**run.values, "kg": float(res.xs[1]), "krc": float(res.ys[3])})
    assert res.value[3, 1] == single["metrics.after.power_W"]
    assert res.linear_stable[3, 1] == (single["verdict.level"] != "unstable")
    assert "runs in" in m.text.content and "best point" in m.text.content

    # the ring sits at the current values (the map's centre) ...
    img = np.asarray(m.image.image)
    assert img.shape == (5 * map_panel.CELL_PX, 5 * map_panel.CELL_PX, 3)
    col, row, inside = map_panel.position_px(res, run.values["kg"], run.values["krc"])
    assert inside and (col, row) == (2.5 * map_panel.CELL_PX, 2.5 * map_panel.CELL_PX)
    # ... and follows an input: kg up by a quarter of the span moves it right by one cell
    kg_new = float(res.xs[3])
    dash.views["bearing"].controls.handles["kg"].value = map_panel.number_input.shown(kg_new)
    assert tick_until(dash, lambda: run.values["kg"] == kg_new and m._shown_current == (kg_new, run.values["krc"]))
    moved = np.asarray(m.image.image)
    assert not np.array_equal(moved, img)
    r0, c0 = ring_centre(render_ring_only(res, (float(res.xs[2]), run.values["krc"])))
    r1, c1 = ring_centre(render_ring_only(res, (kg_new, run.values["krc"])))
    assert c1 - c0 == pytest.approx(map_panel.CELL_PX, abs=0.5) and r1 == pytest.approx(r0, abs=0.5)

    # go to the best point: the values are those of the best cell, set through the inputs
    best = res.best()
    assert best is not None
    before = dash.sim.param_changes
    m.best_button.value = True
    want = res.point(*best)
    assert tick_until(dash, lambda: all(run.values[k] == v for k, v in want.items())), m.text.content
    assert dash.sim.param_changes > before
    ok = res.linear_stable & res.sim_stable & ~res.touchdown
    assert ok[best[1], best[0]] and res.value[best[1], best[0]] == np.min(res.value[ok])

    # go to point (i, j), and a point outside the map is refused with a line, not applied
    m.i.value, m.j.value = 0, 4
    m.goto_button.value = True
    want = res.point(0, 4)
    assert tick_until(dash, lambda: all(run.values[k] == v for k, v in want.items()))
    m.i.value = 7
    m.goto_button.value = True
    assert tick_until(dash, lambda: "no map point (7, 4)" in m.text.content)
    assert all(run.values[k] == v for k, v in want.items())


def render_ring_only(res, current):
    """The map image of an all-stable map with no best frame (only the ring is white)."""
    from dataclasses import replace

    bare = replace(res, value=np.full(res.shape, np.nan))
    return map_panel.render(bare, current)
