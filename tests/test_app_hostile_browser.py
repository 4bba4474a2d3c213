"""Hostile input from a real tab (issue 10): a value too big to be read is refused with a
message in that tab, which reconnects; the simulation and the values in use are unchanged."""

from __future__ import annotations

import polling
from browsers import CEILING_S, RUNNING, chromium, live_server, open_page   # skips the module without Chromium

from app.origin_guard import TOO_BIG_REASON
from maglev_core.bearing.params import SPACE as BEARING


def test_a_value_over_the_size_cap_is_refused_with_a_message_in_that_tab():
    with live_server() as (server, dash), chromium() as b:
        pg = open_page(b, server)
        other = open_page(b, server)     # a second tab: no message
        clients = len(server.get_clients())
        kp = dash.runs["bearing"].values["kp"]
        t0 = dash.runs["bearing"].sim.t_s
        box = pg.get_by_text(BEARING["kp"].label, exact=True).first.locator(
            "xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]//input")
        box.fill("1" * 3_000_000)           # one GUI update of 3 MB, over the 1 MiB cap
        pg.get_by_text(TOO_BIG_REASON).first.wait_for()          # shown in that tab
        pg.get_by_text(RUNNING).first.wait_for()   # and it reconnected
        assert polling.wait_until(lambda: len(server.get_clients()) == clients, CEILING_S)
        assert polling.wait_until(lambda: box.input_value() == "0.4", CEILING_S)   # the value in use
        assert dash.runs["bearing"].values["kp"] == kp == dash.runs["bearing"].sim.values["kp"]
        assert polling.wait_until(lambda: dash.runs["bearing"].sim.t_s > t0 + 0.5, CEILING_S)
        assert other.get_by_text(TOO_BIG_REASON).count() == 0   # only the sender is told
