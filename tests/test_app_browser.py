"""Real-browser tests: Debian's Chromium (no download) driven by Playwright against a live server."""

from __future__ import annotations

import re
import statistics
from pathlib import Path

import numpy as np
import pytest
from browsers import CEILING_MS, CEILING_S, open_page, wait_until   # skips the module without Chromium

from maglev_core.bearing.params import SPACE as BEARING


def L(name: str) -> str:
    """The label the page shows for a bearing parameter (Param.label)."""
    return BEARING[name].label


ARTIFACTS = Path(__file__).resolve().parents[1] / "artifacts"


@pytest.fixture(scope="module")
def shared_page(live, browser):
    server, dash = live
    pg = open_page(browser, server)
    yield pg
    pg.close()


@pytest.fixture()
def page(live, shared_page):
    """One page for the module (a page load costs seconds under software WebGL); every test
    starts from the paper's values on the controls tab."""
    server, dash = live
    dash.sim.command("paper_values")
    assert wait_until(lambda: dash.runs["bearing"].sim.values == dash.presets.reference("bearing"))
    shared_page.get_by_role("tab", name="controls").click()
    number_input(shared_page, L("kp")).wait_for(state="visible", timeout=CEILING_MS)
    return shared_page


def number_input(pg, label: str):
    lab = pg.get_by_text(label, exact=True).first
    return lab.locator("xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]"
                       "//input[contains(@class,'TextInput-input') or contains(@class,'NumberInput-input')]")


def set_number(pg, label: str, value: float) -> None:
    box = number_input(pg, label)
    box.fill(str(value))
    box.press("Enter")


LEGEND_JS = """
([title, series, n]) => {
  const chart = [...document.querySelectorAll('.uplot')].find(
      c => c.querySelector('.u-title') && c.querySelector('.u-title').textContent === title);
  if (!chart) return null;
  const over = chart.querySelector('.u-over');
  const row = [...chart.querySelectorAll('.u-series')].find(
      r => r.querySelector('.u-label') && r.querySelector('.u-label').textContent === series);
  if (!over || !row) return null;
  const b = over.getBoundingClientRect();
  const out = [];
  for (let k = 0; k < n; k++) {   // uPlot updates its legend synchronously on mousemove
    over.dispatchEvent(new MouseEvent('mousemove', {
        clientX: b.left + 2 + (b.width - 4) * k / (n - 1), clientY: b.top + b.height / 2, bubbles: true}));
    const v = parseFloat(row.querySelector('.u-value').textContent);
    if (Number.isFinite(v)) out.push(v);
  }
  return out;
}
"""


def legend_samples(pg, chart_title: str, series: str, n: int = 80) -> list[float]:
    """Sweep the cursor across a chart in the page and read the legend value of ``series``
    at ``n`` positions: the data the page is plotting right now (empty while the chart or its
    series is not drawn yet: callers poll)."""
    return pg.evaluate(LEGEND_JS, [chart_title, series, n]) or []


def plotted(pg, chart_title: str, series: str, cond) -> list[float]:
    """The first legend sweep (:func:`legend_samples`) for which ``cond(samples)`` holds, polled up
    to the ceiling (the value the condition held for, not a second read that may differ)."""
    seen: list = [[]]

    def holds() -> bool:
        seen[0] = legend_samples(pg, chart_title, series)
        return cond(seen[0])

    assert wait_until(holds, timeout=CEILING_S, dt=0.2), (chart_title, series, seen[0])
    return seen[0]


def swing(samples: list[float]) -> float:
    return max(samples) - min(samples)


def test_page_connects_and_the_scene_has_the_meshes(live, page):
    server, dash = live
    assert wait_until(lambda: len(server.get_clients()) >= 1)
    assert wait_until(lambda: page.locator("canvas").count() >= 1)
    names = " ".join(dash.views["bearing"].scene.mesh_names)
    for part in ("stator", "coil_+X", "pm_ring", "rotor/shaft", "rotor/wheel", "sensor_x", "backup_bearing"):
        assert part in names
    f0 = dash.sim.frames      # a few frames drawn after the page is up, then the screenshot
    assert wait_until(lambda: dash.sim.frames - f0 >= 30)
    ARTIFACTS.mkdir(exist_ok=True)
    shot = page.screenshot(path=str(ARTIFACTS / "dashboard_browser.png"))
    assert len(shot) > 20000     # a rendered page, not a blank one


def test_sliders_for_gains_speed_and_unbalance_exist(page):
    for label in map(L, ("kp", "ki", "kd", "kg", "krc", "speed_hz", "unbalance_um")):
        page.get_by_text(label, exact=True).first.wait_for(state="visible", timeout=CEILING_MS)
        assert number_input(page, label).count() == 1, label


def test_slider_in_the_page_changes_the_simulation_and_the_plot(live, page):
    """The plotted swing at the paper's unbalance is read once the page plots the settled run:
    the fixture's reset starts a new run, whose lift-off (0 -> 60 µm in the first 0.35 s) fills
    the 0.2 s window with a swing of ~60 µm, far more than the settled one (~9 µm)."""
    server, dash = live
    run = dash.runs["bearing"]
    assert wait_until(lambda: run.sim.t_s > 1.0)           # past the lift-off and a window more
    settled = np.ptp(run.buffer.latest(int(round(0.2 / run.sim.dt_s)))["x_um"])
    page.get_by_role("tab", name="plots").click()
    before = plotted(page, "Displacement [µm]", "x [µm]", lambda s: len(s) > 5 and swing(s) < 1.5 * settled)
    page.get_by_role("tab", name="controls").click()
    set_number(page, L("unbalance_um"), 40)
    assert wait_until(lambda: run.sim.values["unbalance_um"] == 40.0)
    page.get_by_role("tab", name="plots").click()
    plotted(page, "Displacement [µm]", "x [µm]", lambda s: len(s) > 5 and swing(s) > 3 * swing(before))


def test_plots_update(live, page):
    page.get_by_role("tab", name="plots").click()
    first = plotted(page, "Coil current [A]", "i_x [A]", lambda s: len(s) > 40)
    # new data keeps arriving (polled: a busy software-GL page may skip a beat)
    plotted(page, "Coil current [A]", "i_x [A]", lambda s: len(s) > 40 and s != first)
    server, dash = live
    f0 = dash.sim.frames
    # frames keep going out (their rate, ~30/s, is measured by benchmarks/bench_dashboard.py)
    assert wait_until(lambda: dash.sim.frames - f0 >= 10, timeout=CEILING_S)


def test_enabling_low_power_parts_lowers_the_plotted_current(live, page):
    server, dash = live
    for name in ("enable_cg", "enable_rc"):
        page.get_by_text(L(name), exact=True).first.locator(
            "xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]//input[@type='checkbox']").uncheck()
    assert wait_until(lambda: not dash.runs["bearing"].values["enable_cg"] and not dash.runs["bearing"].values["enable_rc"])
    page.get_by_role("button", name="reset", exact=True).click()
    page.get_by_role("tab", name="plots").click()

    def mean_current(values):
        return statistics.mean(abs(v) for v in values) if values else float("nan")

    pid_only = mean_current(plotted(page, "Coil current [A]", "i_x [A]",
                                    lambda s: mean_current(s) > 0.15))     # PID only: DC ≈ 0.25 A
    page.get_by_role("tab", name="controls").click()
    for name in ("enable_cg", "enable_rc"):
        page.get_by_text(L(name), exact=True).first.locator(
            "xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]//input[@type='checkbox']").check()
    assert wait_until(lambda: dash.runs["bearing"].sim.values["enable_cg"] and dash.runs["bearing"].sim.values["enable_rc"])
    page.get_by_role("tab", name="plots").click()
    plotted(page, "Coil current [A]", "i_x [A]", lambda s: mean_current(s) < 0.3 * pid_only)


def test_csv_export_button_downloads_the_recorded_traces(live, page):
    server, dash = live
    button = page.get_by_role("button", name="download recorded traces (CSV)")
    if not button.is_visible():          # the "view" folder starts collapsed
        page.get_by_text("view", exact=True).first.click()
    with page.expect_download(timeout=CEILING_MS) as info:
        button.click()
    download = info.value
    assert download.suggested_filename.startswith("bearing_traces_t") and download.suggested_filename.endswith(".csv")
    text = Path(download.path()).read_text()
    assert text.startswith("# Maglev Lab ")          # the setup header (issue 11): comment lines
    lines = [line for line in text.splitlines() if not line.startswith("#")]
    header = lines[0].split(",")
    for channel in ("t_s", "x_um", "y_um", "ix_A", "iy_A", "power_W"):
        assert channel in header
    rows = [list(map(float, line.split(","))) for line in lines[1:]]
    assert len(rows) > 1000 and all(len(r) == len(header) for r in rows[:50])
    t = [r[header.index("t_s")] for r in rows]
    dt = dash.runs["bearing"].sim.dt_s
    assert abs((t[1] - t[0]) - dt) < 1e-9          # every sample, at the full rate
    assert all(b > a for a, b in zip(t, t[1:]))


def _shown_time(pg) -> float:
    text = pg.get_by_text(re.compile(r"· t = [0-9.]+ s ·")).first.text_content()
    return float(re.search(r"t = ([0-9.]+) s", text).group(1))


def test_tabs_share_one_run_late_joiner_gets_state_and_closing_leaks_nothing(live, browser, page):
    server, dash = live
    clients_before = len(server.get_clients())
    assert wait_until(lambda: dash.runs["bearing"].sim.t_s > 2.0)
    extra = []
    for _ in range(2):  # two more tabs join late
        extra.append(open_page(browser, server, {"width": 1000, "height": 700}))
    assert wait_until(lambda: len(server.get_clients()) == clients_before + 2, timeout=CEILING_S)
    # a late joiner sees the run in progress, not a fresh one, and the same one as the first tab
    # (the fixture's reset restarted the run at t = 0: it has run past 2 s before the tabs joined)
    assert _shown_time(extra[-1]) > 1.0
    # (polled: a page busy with software WebGL may draw the newest status line a beat late)
    assert wait_until(lambda: abs(_shown_time(extra[-1]) - _shown_time(page)) < 2.0, dt=0.2)
    # a change from one tab reaches the shared run and every tab's controls
    set_number(extra[0], L("unbalance_um"), 7.5)
    assert wait_until(lambda: dash.runs["bearing"].sim.values["unbalance_um"] == 7.5)
    assert wait_until(lambda: number_input(page, L("unbalance_um")).input_value() in ("7.5", "7.50"), timeout=CEILING_S)
    for pg in extra:
        pg.close()
    assert wait_until(lambda: len(server.get_clients()) == clients_before, timeout=CEILING_S)
    t0 = dash.runs["bearing"].sim.t_s
    assert wait_until(lambda: dash.runs["bearing"].sim.t_s > t0 + 0.2, timeout=CEILING_S)  # still running


def test_typed_numbers_parse_like_people_type_and_refusals_show_in_the_page(live, page):
    """Issue 10: a number input reads ``6.2e-4`` exactly; ``1,5`` is refused with a message in
    the page and the input shows the value in use again. (``fill`` puts the text in as one
    edit: typed key by key, the server takes the text that stands for 1 s, see
    app/validation.py; a loaded CI machine cannot promise key gaps shorter than that.)"""
    server, dash = live
    kd = number_input(page, L("kd"))
    kd.fill("5e-4")
    assert wait_until(lambda: dash.runs["bearing"].sim.values["kd"] == 0.0005)
    kd.fill("6.2e-4")
    assert wait_until(lambda: dash.runs["bearing"].sim.values["kd"] == 0.00062)
    kp = number_input(page, L("kp"))
    kp.fill("1,5")
    page.get_by_text(re.compile("decimal point, not a comma")).first.wait_for(state="visible")
    assert wait_until(lambda: kp.input_value() == "0.4")
    assert dash.runs["bearing"].sim.values["kp"] == 0.4
