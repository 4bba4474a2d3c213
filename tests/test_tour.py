"""Issue 8: every tour step of both machines, applied with its *apply* button from the paper
values (in order, as a student follows it), does what its text claims."""

from __future__ import annotations

import re

import numpy as np
import pytest

viser = pytest.importorskip("viser")

from servers import unstarted_dashboard  # noqa: E402

from app import tours  # noqa: E402
from app.dashboard import Dashboard  # noqa: E402
from maglev_core import metrics  # noqa: E402


@pytest.fixture(scope="module")
def dash():
    with unstarted_dashboard() as d:
        yield d


def watch(d: Dashboard, seconds: float) -> dict:
    """Tick the sim thread by hand for ``seconds`` of simulated time; the traces of that time."""
    run = d.runs[d.sim.active]
    t0 = run.sim.t_s
    while run.sim.t_s - t0 < seconds - 1e-9:
        d.sim.tick(min(0.2, seconds - (run.sim.t_s - t0) + 1e-6))
    return run.buffer.latest(int(round((run.sim.t_s - t0) / run.sim.dt_s)))


def harmonics_A(tr: dict, speed_hz: float, dt: float, seconds: float = 0.2) -> np.ndarray:
    n = int(round(seconds / dt))
    ix = tr["ix_A"][-n:]
    w = np.hanning(n)
    spec = np.abs(np.fft.rfft((ix - ix.mean()) * w)) / (w.sum() / 2)
    f = np.fft.rfftfreq(n, dt)
    return np.array([spec[np.argmin(np.abs(f - h * speed_hz))] for h in (1, 2, 3)])


def last(tr: dict, key: str, dt: float, seconds: float = 0.05) -> np.ndarray:
    return tr[key][-int(round(seconds / dt)):]


def contact_span_s(tr: dict) -> tuple[float, float] | None:
    """(first, last) time of backup-bearing contact in ``tr``, from its start; None without contact."""
    hit = np.flatnonzero(tr["contact"] > 0)
    return (tr["t_s"][hit[0]] - tr["t_s"][0], tr["t_s"][hit[-1]] - tr["t_s"][0]) if hit.size else None


def apply(d: Dashboard, system: str, index: int) -> None:
    tour = d.views[system].tour
    tour.go(index - tour.index)
    assert tour.steps[index] is getattr(tours, system.upper())[index]
    before = dict(d.runs[system].values)
    tour.apply_button.value = True        # a click, as the browser sends it (runs its callback)
    d.sim.tick(0.0)                       # the queued requests are applied
    step = tour.steps[index]
    controls = d.views[system].controls
    for name, value in step.settings:      # the controls show exactly what the step says
        shown = controls.handles[name].value
        assert (float(shown) if name in controls.text_numbers else shown) == value
        assert d.runs[system].values[name] == value
    assert {k for k, v in d.runs[system].values.items() if before.get(k) != v} <= {n for n, _ in step.settings}


def take_step(d: Dashboard, system: str, index: int) -> dict:
    """Apply tour step ``index`` of ``system`` (:func:`apply`) and watch it for its ``watch_s``:
    the traces of that time."""
    apply(d, system, index)
    return watch(d, getattr(tours, system.upper())[index].watch_s)


def test_bearing_tour(dash):
    d = dash
    d.sim.command("paper_values")
    d.sim.tick(0.0)
    watch(d, 0.6)
    dt = d.runs["bearing"].sim.dt_s
    steps = tours.BEARING
    # 1 PID only
    tr = take_step(d, "bearing", 0)
    ix = last(tr, "ix_A", dt)
    assert np.mean(ix) == pytest.approx(0.25, abs=0.01) and np.ptp(ix) == pytest.approx(0.36, abs=0.02)
    assert not tr["contact"].any()
    pp_pid = np.ptp(ix)
    h_pid = harmonics_A(tr, 200.0, dt)
    supply_pid = float(np.mean(last(tr, "supply_A", dt)))
    assert supply_pid == pytest.approx(0.49, abs=0.01)
    # 2 C_g
    tr = take_step(d, "bearing", 1)
    assert abs(np.mean(last(tr, "ix_A", dt))) < 0.01
    assert np.mean(last(tr, "x_um", dt)) == pytest.approx(60.5, abs=3.0)
    assert np.mean(last(tr, "supply_A", dt)) == pytest.approx(0.29, abs=0.01)
    assert not tr["contact"].any()
    # 3 RC
    tr = take_step(d, "bearing", 2)
    drop_db = 20 * np.log10(harmonics_A(tr, 200.0, dt) / h_pid)
    assert drop_db[0] <= -27 and drop_db[1] <= -15 and drop_db[2] <= -9, drop_db
    assert np.ptp(last(tr, "ix_A", dt)) < 0.12 * pp_pid
    assert np.mean(last(tr, "supply_A", dt)) == pytest.approx(0.24, abs=0.01)
    # 4 speed 300 Hz
    tr = take_step(d, "bearing", 3)
    assert np.ptp(last(tr, "ix_A", dt)) < 0.1 and not tr["contact"].any()
    # 5 too much k_g: touches down within 1 s (the verdict says unstable beforehand: tests/test_verdict_grid.py)
    tr = take_step(d, "bearing", 4)
    span = contact_span_s(tr)
    assert span is not None and span[0] < 1.0
    # ... through the ≈ 61 Hz mode the text and the badge name (the text said 57 Hz)
    x = tr["x_um"][:np.flatnonzero(tr["contact"] > 0)[0]]
    x = (x - x.mean()) * np.hanning(x.size)
    f = np.fft.rfftfreq(16 * x.size, dt)
    band = (f > 20) & (f < 150)
    said = float(re.search(r"≈ (\d+) Hz mode grows", steps[4].text).group(1))
    assert abs(f[band][np.argmax(np.abs(np.fft.rfft(x, 16 * x.size))[band])] - said) < 2.5
    # 6 lift-off: k_g back, the rotor lifts off and settles within 1 s, no reset
    tr = take_step(d, "bearing", 5)
    t0 = tr["t_s"][0]
    r = np.hypot(tr["x_um"], tr["y_um"])
    span = contact_span_s(tr)
    assert span is None or span[1] < 1.0
    settled = np.flatnonzero(np.abs(r - 85.6) > 15.0)
    assert not settled.size or tr["t_s"][settled[-1]] - t0 < 1.0
    assert d.runs["bearing"].sim.status()["levitating"]


def test_table_tour(dash):
    d = dash
    d.sim.command("system", "table")
    d.sim.command("paper_values")
    d.sim.tick(0.0)
    watch(d, 0.3)
    dt = d.runs["table"].sim.dt_s
    steps = tours.TABLE

    def step_metrics(tr):
        """The step is applied at the first sample of the watched window (the action is taken
        before the next simulated sample): from where the table was to the new set-point."""
        assert tr["ref_um"][-1] != tr["z_um"][0]
        return metrics.step_response(tr["t_s"], tr["z_um"], tr["t_s"][0], tr["z_um"][0], tr["ref_um"][-1])

    apply(d, "table", 0)
    tr = watch(d, steps[0].watch_s)
    m_start = tr["z_um"][0]
    m = step_metrics(tr)
    assert 2.0 < m["overshoot_pct"] < 8.0 and 0.05 < m["rise_time_s"] < 0.15, m
    tr = take_step(d, "table", 1)
    dz = tr["z_um"] - tr["ref_um"]
    assert 150.0 < np.max(np.abs(dz)) < 250.0
    assert np.max(np.abs(dz[-int(0.1 / dt):])) < 20.0 and not d.runs["table"].sim.status()["diverged"]
    # 3 a push at a corner tilts the table by ≈ 4 mrad; the roll / pitch loops level it within ≈ 0.1 s
    tr = take_step(d, "table", 2)
    roll, pitch = np.abs(tr["roll_mrad"]), np.abs(tr["pitch_mrad"])
    assert 3.0 < roll.max() < 5.0 and 3.0 < pitch.max() < 5.5, (roll.max(), pitch.max())
    tilted = np.flatnonzero(np.maximum(roll, pitch) > 0.2)
    assert tr["t_s"][tilted[-1]] - tr["t_s"][0] < 0.15
    assert np.max(np.abs(tr["z_um"] - tr["ref_um"])[-int(0.1 / dt):]) < 20.0
    apply(d, "table", 3)
    tr = watch(d, steps[3].watch_s)
    # the same lift-off as step 1 (after a reset), not the step back down from the nominal gap
    assert tr["ref_um"][-1] == 0.0 and tr["z_um"][0] == pytest.approx(m_start, abs=1e-9), \
        (tr["ref_um"][-1], tr["z_um"][0])   # (the last bits of a reset state differ across numpy versions)
    m_pid = step_metrics(tr)
    assert m_pid["overshoot_pct"] > m["overshoot_pct"] + 3.0 and 8.0 < m_pid["overshoot_pct"] < 14.0, m_pid
    # 5 decoupling: the switch tilts the table ≈ 1 mrad for a moment, levelled within ≈ 0.3 s ...
    tr = take_step(d, "table", 4)
    tilt = np.maximum(np.abs(tr["roll_mrad"]), np.abs(tr["pitch_mrad"]))
    assert 0.5 < tilt.max() < 2.0 and tr["t_s"][np.flatnonzero(tilt > 0.05)[-1]] - tr["t_s"][0] < 0.4

    def step_tilt() -> float:
        d.sim.trigger("table", "step")
        d.sim.tick(0.0)
        tr = watch(d, 1.0)
        return float(max(np.abs(tr["roll_mrad"]).max(), np.abs(tr["pitch_mrad"]).max()))

    # ... and then a step leaks into tilt by < 0.01 mrad (not 0: the pairs differ), decoupled or not
    off = step_tilt()
    assert 0.002 < off < 0.01, off
    d.views["table"].controls.handles["decoupling"].value = True
    d.sim.tick(0.0)
    watch(d, 0.5)
    on = step_tilt()
    assert 0.003 < on < 0.01 and on < off, (on, off)


def test_tour_texts_name_controls_by_their_labels_not_their_identifiers():
    """A student reads "set-point step", not ``step_mm`` (the labels are the controls' own)."""
    import re

    from maglev_core.bearing.params import SPACE as BEARING
    from maglev_core.rotor.params import SPACE as ROTOR
    from maglev_core.table.params import SPACE as TABLE

    names = {p.name for space in (BEARING, TABLE, ROTOR) for p in space if "_" in p.name}
    for steps in (tours.BEARING, tours.TABLE, tours.ROTOR):
        for s in steps:
            found = [n for n in names if re.search(rf"(?<![\w.]){re.escape(n)}(?!\w)", s.title + " " + s.text)]
            assert not found, (s.title, found)


def test_apply_lists_what_it_does_in_the_order_it_does_it():
    """The fixed-PID step resets, then steps (apply_step's order); its *apply:* line said
    "press step; press reset"."""
    from app.panels import Tour
    from maglev_core.table.params import SPACE

    tour = Tour.__new__(Tour)   # does() needs only the space, not a page
    tour.space = SPACE
    step = next(s for s in tours.TABLE if s.reset and s.actions)
    text = tour.does(step)
    assert text.index("press **reset**") < text.index("press **step**"), text
