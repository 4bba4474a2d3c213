"""Issue 8 in a real browser: the guided tour's *apply this step* button, clicked in the page,
changes the controls the step lists (two steps of each machine), and the simulator gets the
same values. Every wait polls a condition with a generous ceiling."""

from __future__ import annotations

import pytest
from browsers import CEILING_MS, open_page, sync_api, wait_until   # skips the module without Chromium

from app import tours
from maglev_core.bearing.params import SPACE as BEARING
from maglev_core.table.params import SPACE as TABLE

from test_app_browser import number_input


@pytest.fixture(scope="module")
def page(live, browser):
    server, dash = live
    pg = open_page(browser, server)
    pg.get_by_role("tab", name="controls").click()
    yield pg
    pg.close()


def _button(page, name: str):
    return page.locator("button:visible", has_text=name).first


def _title(page, steps: list, index: int):
    """The visible tour title of step ``index`` (0-based) of ``steps``."""
    return page.locator("strong:visible", has_text=f"Tour {index + 1}/{len(steps)} — {steps[index].title}")


def _go_to(page, tour, index: int) -> None:
    """Click "next ▶" until the tour shows step ``index`` (0-based) of its steps: after each click,
    wait (the full ceiling) until the server has moved on, so a slow page is never clicked twice
    for one step (the tour stops at its last step: an extra click overshot, then never got back)."""
    assert tour.index <= index
    while tour.index < index:
        was = tour.index
        _button(page, "next ▶").click()
        assert wait_until(lambda: tour.index == was + 1), (was, tour.index)
    _title(page, tour.steps, index).first.wait_for(timeout=CEILING_MS)


def _checkbox(page, label: str):
    return page.get_by_label(label, exact=True).first     # viser's checkbox label has for= its input


def _dropdown(page, label: str) -> str:
    """The shown value of a dropdown (a folder may carry the same name: take the control's label)."""
    return page.locator(f"xpath=//label[normalize-space(.)='{label}']/ancestor::div"
                        "[contains(@class,'mantine-Flex-root')][1]//input").first.input_value(timeout=CEILING_MS)


def _shown_number(page, label: str) -> float | None:
    try:
        return float(number_input(page, label).first.input_value(timeout=2000))
    except (ValueError, sync_api.Error):
        return None


def test_bearing_tour_apply_buttons_change_the_controls(live, page):
    server, dash = live
    def values():
        return dash.runs["bearing"].values

    # step 1 "PID only": C_g and RC switch off — the checkboxes in the page follow
    _go_to(page, dash.views["bearing"].tour, 0)
    assert _checkbox(page, BEARING["enable_cg"].label).is_checked()
    _button(page, "apply this step").click()
    assert wait_until(lambda: not _checkbox(page, BEARING["enable_cg"].label).is_checked()
                      and not _checkbox(page, BEARING["enable_rc"].label).is_checked())
    assert wait_until(lambda: values()["enable_cg"] is False and values()["enable_rc"] is False)
    # step 4 "Change the speed": the speed box shows 300 and the simulator runs at 300 Hz
    _go_to(page, dash.views["bearing"].tour, 3)
    assert wait_until(lambda: _shown_number(page, BEARING["speed_hz"].label) == 200.0)
    _button(page, "apply this step").click()
    assert wait_until(lambda: _shown_number(page, BEARING["speed_hz"].label) == 300.0)
    assert wait_until(lambda: values()["speed_hz"] == 300.0)
    # step 5 "Too much k_g": two values at once
    _go_to(page, dash.views["bearing"].tour, 4)
    _button(page, "apply this step").click()
    assert wait_until(lambda: _shown_number(page, BEARING["kg"].label) == 1500.0
                      and _shown_number(page, BEARING["speed_hz"].label) == 200.0)


def test_table_tour_apply_buttons_change_the_controls(live, page):
    server, dash = live
    dash.sim.command("system", "table")
    assert wait_until(lambda: dash.sim.active == "table")
    _title(page, tours.TABLE, 0).first.wait_for(timeout=CEILING_MS)
    def values():
        return dash.runs["table"].values

    # step 4 "Fuzzy or fixed PID": the controller dropdown shows the fixed PID
    _go_to(page, dash.views["table"].tour, 3)
    assert _dropdown(page, TABLE["controller"].label) != "pid"
    _button(page, "apply this step").click()
    assert wait_until(lambda: _dropdown(page, TABLE["controller"].label) == "pid")
    assert wait_until(lambda: values()["controller"] == "pid")
    # step 5 "Decoupling": pair 1 +20 % and decoupling off
    _go_to(page, dash.views["table"].tour, 4)
    assert _checkbox(page, TABLE["decoupling"].label).is_checked()
    _button(page, "apply this step").click()
    assert wait_until(lambda: _shown_number(page, TABLE["pair1_strength_pct"].label) == 20.0
                      and not _checkbox(page, TABLE["decoupling"].label).is_checked())
    assert wait_until(lambda: values()["pair1_strength_pct"] == 20.0 and values()["decoupling"] is False)
