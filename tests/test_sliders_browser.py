"""Issue 21 in Chromium with the mouse: drag a slider and the simulation follows while the button
is still down; on release the value is the box's; a value typed into the box is taken exactly.
On the bearing (k_p, k_g, then k_D typed), the whole rotor (its speed) and the table (K_p0 of heave)."""

from __future__ import annotations

import pytest

from browsers import CEILING_MS, CEILING_S, open_page, wait_until
from test_app_browser import legend_samples, number_input

from app.request_queue import Kind
from maglev_core.params import TRACK_STEPS

#: mouse moves per drag, each waited for until the simulator has the new value (≥ 5 changes)
MOVES = 6


@pytest.fixture(scope="module")
def page(live, browser):
    server, dash = live
    pg = open_page(browser, server, viewport={"width": 1280, "height": 900})
    pg.get_by_role("tab", name="controls").click()
    yield pg
    pg.close()


def _show(dash, system: str) -> None:
    if dash.sim.active != system:
        dash.sim.command(Kind.SYSTEM, system)
    assert wait_until(lambda: dash.sim.active == system and dash.runs[system].sim is not None
                      and system in dash.views)
    dash.sim.command(Kind.PAPER_VALUES)
    assert wait_until(lambda: dash.runs[system].sim.values == dash.presets.reference(system))


def drag(pg, dash, system: str, name: str, px_per_move: float, chart: tuple[str, str] | None = None) -> list:
    """Press the mouse on ``name``'s thumb, move it MOVES times by ``px_per_move`` (waiting each time
    until the simulator has a new value), then release. Returns the simulator's values seen while
    the button was down; asserts the chart ``(title, series)`` changed meanwhile."""
    view = dash.views[system]
    track = view.controls.tracks[name]
    run = dash.runs[system]
    root = pg.locator(f'[id="{track.slider._impl.uuid}"]')
    root.scroll_into_view_if_needed()
    thumb = root.locator(".mantine-Slider-thumb")
    thumb.wait_for(state="visible", timeout=CEILING_MS)
    box = thumb.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    before = legend_samples(pg, *chart) if chart else None
    seen = [run.sim.values[name]]
    pg.mouse.move(x, y)
    pg.mouse.down()
    try:
        for k in range(1, MOVES + 1):
            pg.mouse.move(x + k * px_per_move, y, steps=2)
            assert wait_until(lambda: run.sim.values[name] != seen[-1]), (name, k, seen)
            seen.append(run.sim.values[name])
        if chart:   # the page's coil-current plot moved on while the thumb is held
            assert wait_until(lambda: (now := legend_samples(pg, *chart)) and now != before), chart
    finally:
        pg.mouse.up()
    return seen


def released_value_is_the_box(dash, pg, system: str, name: str) -> None:
    view = dash.views[system]
    p = view.controls.space[name]
    run = dash.runs[system]
    box_in_page = number_input(pg, p.label).first
    assert wait_until(lambda: run.sim.values[name] == p.coerce(view.controls.handles[name].value)
                      == p.at_position(int(view.controls.tracks[name].slider.value)))
    assert wait_until(lambda: p.coerce(box_in_page.input_value()) == run.sim.values[name])


def type_into(pg, dash, system: str, name: str, text: str) -> None:
    box = number_input(pg, dash.views[system].controls.space[name].label).first
    box.scroll_into_view_if_needed()
    box.fill(text)
    box.press("Enter")


def test_dragging_kp_and_kg_drives_the_bearing_live_and_kd_typed_is_exact(live, page):
    server, dash = live
    _show(dash, "bearing")
    for name, px in (("kp", 3.0), ("kg", -3.0)):       # k_p up to ≈ 0.65, k_g down to ≈ 300: both stable
        seen = drag(page, dash, "bearing", name, px, chart=("Coil current [A]", "i_x [A]"))
        assert len(set(seen)) >= MOVES, (name, seen)         # ≥ 5 changes while the button was down
        released_value_is_the_box(dash, page, "bearing", name)
    dash.views["bearing"].controls.handles["kd"].value = "0.0005"      # away from the paper's 0.00062
    assert wait_until(lambda: dash.runs["bearing"].sim.values["kd"] == 0.0005)
    type_into(page, dash, "bearing", "kd", "6.2e-4")
    assert wait_until(lambda: dash.runs["bearing"].sim.values["kd"] == 0.00062)
    assert dash.views["bearing"].controls.tracks["kd"].slider.value == \
        dash.views["bearing"].controls.space["kd"].nearest_position(0.00062)


@pytest.mark.parametrize("system, name", [("rotor", "speed_hz"), ("table", "kp_z")])
def test_dragging_the_rotor_speed_or_a_table_gain_drives_that_machine(live, page, system, name):
    server, dash = live
    _show(dash, system)
    seen = drag(page, dash, system, name, 3.0)
    assert len(set(seen)) >= MOVES and seen[-1] > seen[0], seen
    released_value_is_the_box(dash, page, system, name)
    assert 0 < dash.views[system].controls.tracks[name].slider.value < TRACK_STEPS


def test_arrow_keys_step_a_slider_and_space_backspace_run_pause_reset(live, page):
    """An arrow key on a focused thumb moves one track position (the value that position stands
    for reaches the simulator); Space pauses and runs, Backspace resets (viser's command hotkeys)."""
    server, dash = live
    _show(dash, "bearing")
    track = dash.views["bearing"].controls.tracks["kg"]
    run = dash.runs["bearing"]
    thumb = page.locator(f'[id="{track.slider._impl.uuid}"]').locator(".mantine-Slider-thumb")
    thumb.scroll_into_view_if_needed()
    pos = int(track.slider.value)
    thumb.focus()
    thumb.press("ArrowRight")
    want = track.p.at_position(pos + 1)
    assert wait_until(lambda: run.sim.values["kg"] == want), (run.sim.values["kg"], want)
    thumb.press("ArrowLeft")
    assert wait_until(lambda: run.sim.values["kg"] == track.p.at_position(pos))
    page.get_by_text("Keys:", exact=False).first.wait_for(timeout=CEILING_MS)    # the hint in the page
    page.locator("body").click(position={"x": 600, "y": 700})      # the 3D view: no text box focused
    page.keyboard.press("Space")
    assert wait_until(lambda: not dash.sim.running)
    page.keyboard.press("Space")
    assert wait_until(lambda: dash.sim.running)
    assert wait_until(lambda: run.sim.t_s > 1.0)
    page.keyboard.press("Backspace")
    assert wait_until(lambda: run.sim.t_s < 1.0)
