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
    m.metric.value = "coil current peak-to-peak at the end [A]"
    m.compute_button.value = True              # a click, as the browser sends it
    assert tick_until(dash, lambda: m.worker.result is not None and m._shown_serial == m.worker.serial), \
        m.text.content
    res = m.worker.result
    run = dash.runs["bearing"]
    assert (res.x_name, res.y_name) == ("kg", "krc") and res.shape == (5, 5)
    assert res.xs[0] == pytest.approx(0.5 * run.values["kg"]) and res.xs[-1] == pytest.approx(1.5 * run.values["kg"])
    # a map point is the scenario run of its values (the same floats)
    single = engine.run_point("bearing", {**run.values, "kg": float(res.xs[1]), "krc": float(res.ys[3])})
    assert res.value[3, 1] == single["metrics.after.pp_current_A"]
    assert res.linear_stable[3, 1] == (single["verdict.level"] != "unstable")
    assert "runs in" in m.text.content and "best point" in m.text.content

    # the ring sits at the current values (the map's centre) ...
    img = np.asarray(m.image.image)
    where = m.worker.picture[1]
    col, row, inside = map_panel.position_px(res, where, run.values["kg"], run.values["krc"])
    assert inside and (col, row) == pytest.approx((0.5 * (where[0] + where[1]), 0.5 * (where[2] + where[3])))
    # ... and follows an input: kg up by a quarter of the span moves it right by one cell
    kg_new = float(res.xs[3])
    dash.views["bearing"].controls.handles["kg"].value = map_panel.number_input.shown(kg_new)
    assert tick_until(dash, lambda: run.values["kg"] == kg_new and m._shown_current == (kg_new, run.values["krc"]))
    moved = np.asarray(m.image.image)
    assert not np.array_equal(moved, img)
    r0, c0 = ring_centre(render_ring_only(res, where, (float(res.xs[2]), run.values["krc"])))
    r1, c1 = ring_centre(render_ring_only(res, where, (kg_new, run.values["krc"])))
    cell = (where[1] - where[0]) / 4
    assert c1 - c0 == pytest.approx(cell, abs=0.5) and r1 == pytest.approx(r0, abs=0.5)

    # go to the best point: the values are those of the best cell, set through the inputs
    best = res.best()
    assert best is not None
    before = dash.sim.param_changes
    m.best_button.value = True
    want = res.point(*best)
    assert tick_until(dash, lambda: all(run.values[k] == v for k, v in want.items())), m.text.content
    assert dash.sim.param_changes > before
    ok = res.linear_stable & res.sim_stable & ~res.touchdown
    assert ok[best[1], best[0]] and res.value[best[1], best[0]] <= np.min(res.value[ok]) + res.noise
    assert res.value[2, 2] - res.value[best[1], best[0]] > res.noise     # better than the current values
    shown = dash.views["bearing"].controls.handles
    assert all(shown[k].value == map_panel.number_input.shown(v) and len(shown[k].value) <= 6
               for k, v in want.items()), [shown[k].value for k in want]    # "604", not "604.1666666666666"

    # go to point (i, j), and a point outside the map is refused with a line, not applied
    m.i.value, m.j.value = 0, 4
    m.goto_button.value = True
    want = res.point(0, 4)
    assert tick_until(dash, lambda: all(run.values[k] == v for k, v in want.items()))
    m.i.value = 7
    m.goto_button.value = True
    assert tick_until(dash, lambda: "no map point (7, 4)" in m.text.content)
    assert all(run.values[k] == v for k, v in want.items())


def render_ring_only(res, where, current):
    """The ring alone, painted on a black picture with the map's grid at ``where`` (only the ring is white)."""
    return map_panel.render(res, (np.zeros((400, 440, 3), np.uint8), where), current)


def test_best_point_only_beyond_the_noise_and_nearest_the_current_values():
    """Issue 22 point 7: 6.714 W against 6.72 W at the current values is no best point (the
    power's noise is 0.01 W); a real gain is, and of the cells as good as the lowest the one
    nearest the current values is chosen, not one at the map's edge."""
    from maglev_core.sweep.live_map import MapResult

    xs, ys = np.arange(5.0), np.arange(5.0)
    ones = np.ones((5, 5), bool)
    value = np.full((5, 5), 6.72)
    value[0, 4] = 6.714                                  # the edge: within the noise
    res = MapResult("bearing", "kg", "krc", xs, ys, "metrics.after.power_W", value, ones, ones, ~ones, {}, 0.0,
                    around=(2.0, 2.0))
    assert res.noise == 0.01 and res.best() is None
    value[1, 2], value[0, 4] = 6.69, 6.689            # two cells as good: the one nearer the ring
    assert res.best() == (2, 1)
    value[2, 2] = 7.0
    res.linear_stable[1, 2] = False                    # unstable points are never best nor in the scale
    assert res.best() == (4, 0)
    lo, hi = res.colour_range()
    assert lo == pytest.approx(6.689) and hi <= 6.72 + 1e-9   # the quantile, not the 7.0 outlier


def test_map_processes_started_before_the_first_map_and_the_map_does_not_wait_for_them():
    """Issue 22 point 11: with ``prestart_s`` the panel starts the map processes once the bearing
    has been shown that long (the sim thread's publishes), before any map is asked for; the page
    says nothing about it, and the first map then waits for no process start."""
    from servers import free_port

    from app.dashboard import Dashboard

    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    d = Dashboard(server, preset="xu2017", start=False, map_prestart_s=0.2)
    try:
        m = d.map
        assert m.worker.pids() == []
        assert tick_until(d, lambda: m.worker.preparing or m.worker.pids())
        assert "starting" not in m.text.content and "computing" not in m.text.content, m.text.content
        assert tick_until(d, lambda: len(m.worker.pids()) == m.worker.workers and not m.worker.busy), m.worker.state
        assert m.worker.started_s > 0 and m.worker.result is None       # started, no map computed
        m.n = 3
        m.compute_button.value = True
        assert tick_until(d, lambda: m.worker.result is not None), m.text.content
        assert m.worker.map_waited_start_s == 0.0                        # the processes were ready
    finally:
        d.stop()
        server.stop()
