"""Issue 22: every tour claim is visible on the screen it names. For each step of each tour
(bearing, table, rotor), the page's own *apply this step* button is clicked at 1280×720 and the
thing the text says to watch is read from what the page shows — the live figures' table, the
banner's chips, the stability / Campbell text, the 3D view's pixels — polled until it shows
(a page that never shows it fails at the ceiling). The simulator-side numbers of the same steps
are tests/test_tour.py's."""

from __future__ import annotations

import re

import pytest
from browsers import red_px, wait_until   # skips the module without Chromium

from app import tours

from test_tour_browser import _button, _go_to


FIGURE_JS = """(label) => {
  const cells = [...document.querySelectorAll('td')];
  const i = cells.findIndex(c => c.textContent.trim() === label && c.offsetParent !== null);
  return i >= 0 && cells[i + 1] ? cells[i + 1].textContent.trim() : null;
}"""
def numbers(text: str | None) -> list[float]:
    """The numbers of a figure cell ("0.0279 A", "60.5 µm / 60.4 µm", "−0.000100 A"), in the
    units the cell names (the figures write every quantity in one unit: A, µm, W, s, %)."""
    if not text:
        return []
    return [float(m.replace("−", "-").replace(",", "")) for m in re.findall(r"[−-]?\d[\d,]*\.?\d*", text)]


def figure(pg, label: str) -> list[float]:
    return numbers(pg.evaluate(FIGURE_JS, label))


def shows(pg, label: str, cond) -> None:
    """Poll until the figure ``label`` shows numbers for which ``cond(numbers)`` holds."""
    seen = {}

    def ok() -> bool:
        seen["v"] = figure(pg, label)
        return bool(seen["v"]) and cond(seen["v"])
    assert wait_until(ok, dt=0.25), (label, seen.get("v"))


def text_shows(pg, pattern: str) -> None:
    """Wait until a visible text matches ``pattern`` (case-insensitive)."""
    pg.locator(":visible", has_text=re.compile(pattern, re.IGNORECASE)).first.wait_for()




@pytest.fixture(scope="module")
def page(page_720):
    return page_720


def apply_step(page, dash, machine: str, index: int) -> None:
    """Show step ``index`` of the machine's tour and click its *apply this step* in the page;
    wait until the simulation has its settings."""
    tour = dash.views[machine].tour
    _go_to(page, tour, index)
    step = tour.steps[index]
    page.get_by_role("tab", name="controls").click()
    _button(page, "apply this step").click()
    run = dash.runs[machine]
    assert wait_until(lambda: all(run.values[k] == v for k, v in step.settings))
    page.get_by_role("tab", name="plots").click()


def start(page, dash, machine: str) -> None:
    dash.sim.command("system", machine)
    assert wait_until(lambda: dash.sim.active == machine and dash.runs[machine].sim is not None)
    dash.sim.command("paper_values")
    assert wait_until(lambda: dash.runs[machine].sim.values == dash.presets.reference(machine)
                      and dash.runs[machine].sim.t_s > 0.5)
    dash.views[machine].tour.go(-dash.views[machine].tour.index)


def test_bearing_tour_claims_show_on_the_page(live, page):
    server, dash = live
    start(page, dash, "bearing")
    steps = tours.BEARING
    # 1 PID only: DC ≈ 0.25 A, ripple ≈ 0.36 A p-p, supply ≈ 0.49 A (figures); harmonics: the spectrum
    apply_step(page, dash, "bearing", 0)
    shows(page, "i_x DC", lambda v: abs(v[0] - 0.25) < 0.015)
    shows(page, "i_x p-p", lambda v: abs(v[0] - 0.36) < 0.03)
    shows(page, "supply current", lambda v: abs(v[0] - 0.49) < 0.015)
    # 2 C_g: DC → 0, ≈ 60 µm off-centre, supply ≈ 0.29 A
    apply_step(page, dash, "bearing", 1)
    shows(page, "i_x DC", lambda v: abs(v[0]) < 0.01)
    shows(page, "offset x / y", lambda v: len(v) >= 2 and abs(v[0] - 60) < 4 and abs(v[1] - 60) < 4)
    shows(page, "supply current", lambda v: abs(v[0] - 0.29) < 0.015)
    # 3 RC: p-p → ≈ 0.03 A, supply ≈ 0.24 A
    apply_step(page, dash, "bearing", 2)
    shows(page, "i_x p-p", lambda v: v[0] < 0.045)
    shows(page, "supply current", lambda v: abs(v[0] - 0.24) < 0.015)
    # 4 300 Hz: p-p stays below 0.1 A
    apply_step(page, dash, "bearing", 3)
    assert wait_until(lambda: dash.runs["bearing"].sim.values["speed_hz"] == 300.0)
    shows(page, "i_x p-p", lambda v: v[0] < 0.1)
    # 5 too much k_g: the badge says unstable; the rotor touches down (the banner, the rings red)
    apply_step(page, dash, "bearing", 4)
    text_shows(page, r"unstable")
    assert wait_until(lambda: red_px(page) > 300, dt=0.1), "the backup rings never showed red"
    text_shows(page, r"touch(ed)? ?down")
    # 6 lift-off: "touched down for … s at t = …, levitating again", then the rings grey again
    apply_step(page, dash, "bearing", 5)
    text_shows(page, r"levitating again")
    assert wait_until(lambda: red_px(page) < 100, dt=0.3), "the rings stayed red after the lift-off"
    shows(page, "offset x / y", lambda v: len(v) >= 2 and abs(v[0] - 60) < 6)
    assert steps[5].title == "Lift-off"


def peak_abs(page, chart: str, series: str, above: float) -> None:
    """Poll the chart's plotted data (its legend, swept across) until ``series`` reaches |value| >
    ``above``: the event is on the screen, in the chart the text names."""
    from test_app_browser import legend_samples

    seen = {}

    def ok() -> bool:
        s = legend_samples(page, chart, series, n=120)
        seen["max"] = max((abs(v) for v in s), default=None)
        return seen["max"] is not None and seen["max"] > above
    assert wait_until(ok, dt=0.05), (chart, series, seen)


def test_table_tour_claims_show_on_the_page(live, page):
    server, dash = live
    start(page, dash, "table")
    # 1 lift-off step: ≈ 5 % overshoot, ≈ 0.1 s rise (the figures beside the plots)
    apply_step(page, dash, "table", 0)
    shows(page, "step: overshoot", lambda v: 2.0 < v[0] < 8.0)
    shows(page, "step: rise 10–90 %", lambda v: 0.05 < v[0] < 0.15)
    # 2 push: ≈ 0.2 mm, and it returns
    apply_step(page, dash, "table", 1)
    shows(page, "push: peak", lambda v: 0.15 < v[0] < 0.25)
    shows(page, "push: final error", lambda v: abs(v[0]) < 20.0)
    # 3 corner push: ≈ 4 mrad in roll and pitch (the α, β plot for a second; the figures keep it)
    apply_step(page, dash, "table", 2)
    shows(page, "push: peak tilt α / β", lambda v: len(v) == 2 and 3.0 < v[0] < 5.0 and 3.0 < v[1] < 5.5)
    # 4 fixed PID: reset and the same step, ≈ 11 % overshoot
    apply_step(page, dash, "table", 3)
    shows(page, "step: overshoot", lambda v: 8.0 < v[0] < 14.0)
    # 5 decoupling off, pair 1 +20 %: the switch tilts the table ≈ 1 mrad for a moment
    apply_step(page, dash, "table", 4)
    peak_abs(page, "Roll α, pitch β [mrad]", "α [mrad]", 0.5)


def test_rotor_tour_claims_show_on_the_page(live, page):
    server, dash = live
    start(page, dash, "rotor")
    # 1 the whole rotor: both orbits ≈ 60 µm off-centre, p-p ≈ 0.04 A, supply ≈ 0.24 A; Campbell shades below ≈ 140 Hz
    apply_step(page, dash, "rotor", 0)
    shows(page, "offset at A x / y", lambda v: abs(v[0] - 60) < 5 and abs(v[1] - 60) < 5)
    shows(page, "offset at B x / y", lambda v: abs(v[0] - 60) < 5 and abs(v[1] - 60) < 5)
    shows(page, "A-x current DC / p-p", lambda v: len(v) == 2 and v[1] < 0.05)
    shows(page, "supply current", lambda v: abs(v[0] - 0.24) < 0.015)
    text_shows(page, r"stable at 200 Hz")
    text_shows(page, r"on the grid: 0–1[34]\d Hz")
    base = red_px(page)      # levitating: the axis side view's red clearance lines, no ring in contact
    # 2 gimbal: A x ≈ 88 µm, B x ≈ 33 µm
    apply_step(page, dash, "rotor", 1)
    shows(page, "offset at A x / y", lambda v: abs(v[0] - 88) < 6)
    shows(page, "offset at B x / y", lambda v: abs(v[0] - 33) < 6)
    # 3 PID + C_g at 100 Hz: p-p ≈ 0.36 A; Campbell shades from ≈ 120 Hz
    apply_step(page, dash, "rotor", 2)
    shows(page, "A-x current DC / p-p", lambda v: len(v) == 2 and abs(v[1] - 0.36) < 0.05)
    text_shows(page, r"on the grid: 1[23]\d–400 Hz")
    # 4 200 Hz: touches of the backup bearings (rings red in 3D, the banner), orbits out to the clearance
    apply_step(page, dash, "rotor", 3)
    text_shows(page, r"touch(ed)? ?down")
    assert wait_until(lambda: red_px(page) > base + 200, dt=0.1), "the backup rings never showed red"
    # 5 cross-feedback (c_v 0.6, k_d −10): lifts off and settles; the Campbell diagram shades no speed
    apply_step(page, dash, "rotor", 4)
    text_shows(page, r"stable at 200 Hz")
    assert wait_until(lambda: red_px(page) < base + 60, dt=0.3), "the rings stayed red"
    # 6 200 Hz and RC: p-p ≈ 0.03 A, supply ≈ 0.24 A
    apply_step(page, dash, "rotor", 5)
    shows(page, "A-x current DC / p-p", lambda v: len(v) == 2 and v[1] < 0.05)
    shows(page, "supply current", lambda v: abs(v[0] - 0.24) < 0.015)
