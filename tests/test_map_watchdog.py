"""The parameter map's worker processes are supervised (issue 20, case 7), like the analysis
children: a worker killed (SIGKILL) or stopped (SIGSTOP) — between maps or in the middle of
one — is replaced, the map in progress is computed again, and the page says what happened;
a worker over the CPU-time rule is killed and replaced, and a map that keeps failing ends
with a message instead of "computing…" for ever."""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest

viser = pytest.importorskip("viser")

from polling import CEILING_S, wait_until  # noqa: E402
from servers import tick_until, unstarted_dashboard  # noqa: E402

from app import map_panel  # noqa: E402
from app.analysis_worker import proc_state  # noqa: E402
from maglev_core.sweep import live_map  # noqa: E402


@pytest.fixture(scope="module")
def dash():
    with unstarted_dashboard() as d:
        d.map.n = 5                    # 25 runs: the supervision, not the speed
        yield d


def gone(pid: int) -> bool:
    """The process has ended (no /proc entry, or a zombie waiting to be reaped)."""
    return proc_state(pid) in (None, b"Z", b"X")


def compute_via_the_page(d) -> None:
    m = d.map
    serial = m.worker.serial
    m.compute_button.value = True              # a click, as the browser sends it
    assert tick_until(d, lambda: m.worker.serial > serial and m._shown_serial == m.worker.serial), m.text.content
    assert m.worker.error is None, m.worker.error
    assert "runs in" in m.text.content


#: the picture's axis and colour-bar labels a request carries (MapWorker.request, since the map's
#: picture is drawn in the map process)
LABELS = ("k_g", "k_rc", "supply power [W]")


def long_map_request(d) -> tuple:
    """A map whose every point runs 20 s of simulated time: seconds of CPU per chunk, so a
    signal sent once it is computing lands in the middle of it."""
    run = d.runs["bearing"]
    values = dict(run.values, duration_s=20.0)
    xs = live_map.axis_values(d.map.space, "kg", values["kg"], 0.5, 3)
    ys = live_map.axis_values(d.map.space, "krc", values["krc"], 0.5, 4)
    return ("bearing", values, "kg", xs, "krc", ys, "metrics.after.power_W", LABELS)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGSTOP])
def test_a_worker_killed_or_stopped_between_maps_is_replaced(dash, sig):
    m, w = dash.map, dash.map.worker
    compute_via_the_page(dash)                 # the processes exist
    old = w.pids()
    restarts = w.restarts
    os.kill(old[0], sig)
    try:
        assert tick_until(dash, lambda: w.restarts > restarts and w.restarting is None and w.pids()
                          and not set(w.pids()) & set(old)), (w.state, w.restarting, w.note)
        why = "ended (exit code -9)" if sig == signal.SIGKILL else "was stopped"
        assert tick_until(dash, lambda: f"watchdog: a map process {why}: replaced by new processes" in m.text.content), \
            m.text.content
        assert wait_until(lambda: all(gone(p) for p in old))   # the stopped one was killed, not left behind
        compute_via_the_page(dash)             # and the next map works (it raised BrokenProcessPool before)
    finally:
        for p in old:
            if not gone(p):
                os.kill(p, signal.SIGKILL)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGSTOP])
def test_a_worker_killed_or_stopped_mid_map_is_replaced_and_the_map_computed_again(dash, sig):
    m, w = dash.map, dash.map.worker
    compute_via_the_page(dash)
    serial, restarts = w.serial, w.restarts
    args = long_map_request(dash)
    w.request(*args)
    assert wait_until(lambda: w.state == "computing", CEILING_S, 0.005)
    old = w.pids()
    os.kill(old[-1], sig)
    try:
        assert tick_until(dash, lambda: w.serial > serial), (w.state, w.restarting, w.note)
        assert w.error is None, w.error
        assert w.restarts > restarts
        why = "ended (exit code -9)" if sig == signal.SIGKILL else "was stopped"
        assert w.note == f"a map process {why}: new processes computed the map again", w.note
        assert tick_until(dash, lambda: f"watchdog: {w.note}" in m.text.content), m.text.content
        res = w.result
        assert (res.x_name, res.y_name, res.shape) == ("kg", "krc", (4, 3))
        assert np.array_equal(res.ys, args[5]) and np.array_equal(res.xs, args[3])
        assert wait_until(lambda: all(gone(p) for p in old))
    finally:
        for p in old:
            if not gone(p):
                os.kill(p, signal.SIGKILL)


def test_a_worker_over_the_cpu_time_rule_is_replaced_and_a_map_that_keeps_failing_says_so():
    """With a CPU-time limit below what a chunk needs, each attempt is killed as hung: after
    MAX_ATTEMPTS the map fails with a message (the page shows it), never 'computing…' for ever."""
    w = map_panel.MapWorker(workers=1, hang_s=lambda points, samples: 0.05)
    try:
        from maglev_core.presets import load_preset
        from maglev_core.systems import get_system

        values = dict(load_preset("xu2017").values, duration_s=20.0)   # ~3 s of CPU: past the first check
        space = get_system("bearing").space
        xs = live_map.axis_values(space, "kg", values["kg"], 0.5, 3)
        ys = live_map.axis_values(space, "krc", values["krc"], 0.5, 3)
        w.request("bearing", values, "kg", xs, "krc", ys, "metrics.after.power_W", LABELS)
        assert wait_until(lambda: w.serial > 0 and not w.busy), (w.state, w.note)
        assert w.result is None and w.restarts == map_panel.MAX_ATTEMPTS
        assert f"failed {map_panel.MAX_ATTEMPTS} times in a row" in w.error
        assert "s of CPU time without answering (limit 0 s)" in w.error, w.error
    finally:
        w.stop()
    assert map_panel.hang_cpu_s(313, 8000) > 10 * 313 * 0.013   # the real rule: ≥ 10× a measured point
