"""Hostile input from a real tab (issue 10): a value too big to be read is refused with a
message in that tab, which reconnects; the simulation and the values in use are unchanged."""

from __future__ import annotations

import re
from pathlib import Path

import polling
import pytest

sync_api = pytest.importorskip("playwright.sync_api")
CHROMIUM = Path("/usr/bin/chromium")
if not CHROMIUM.exists():  # pragma: no cover
    pytest.skip("needs /usr/bin/chromium", allow_module_level=True)

from servers import free_port  # noqa: E402

from app.origin_guard import TOO_BIG_REASON  # noqa: E402
from app.server import shutdown, start  # noqa: E402
from maglev_core.bearing.params import SPACE as BEARING  # noqa: E402

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
CEILING_S = 90.0
CEILING_MS = int(CEILING_S * 1000)


def test_a_value_over_the_size_cap_is_refused_with_a_message_in_that_tab():
    server, dash = start(port=free_port())
    try:
        with sync_api.sync_playwright() as p:
            b = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
            try:
                pg = b.new_page(viewport={"width": 1400, "height": 1000})
                pg.set_default_timeout(CEILING_MS)
                pg.goto(f"http://127.0.0.1:{server.get_port()}/")
                pg.get_by_text(re.compile(r"· running ·")).first.wait_for()
                other = b.new_page(viewport={"width": 1400, "height": 1000})   # a second tab: no message
                other.set_default_timeout(CEILING_MS)
                other.goto(f"http://127.0.0.1:{server.get_port()}/")
                other.get_by_text(re.compile(r"· running ·")).first.wait_for()
                clients = len(server.get_clients())
                kp = dash.runs["bearing"].values["kp"]
                t0 = dash.runs["bearing"].sim.t_s
                box = pg.get_by_text(BEARING["kp"].label, exact=True).first.locator(
                    "xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]//input")
                box.fill("1" * 3_000_000)           # one GUI update of 3 MB, over the 1 MiB cap
                pg.get_by_text(TOO_BIG_REASON).first.wait_for()          # shown in that tab
                pg.get_by_text(re.compile(r"· running ·")).first.wait_for()   # and it reconnected
                assert polling.wait_until(lambda: len(server.get_clients()) == clients, CEILING_S)
                assert polling.wait_until(lambda: box.input_value() == "0.4", CEILING_S)   # the value in use
                assert dash.runs["bearing"].values["kp"] == kp == dash.runs["bearing"].sim.values["kp"]
                assert polling.wait_until(lambda: dash.runs["bearing"].sim.t_s > t0 + 0.5, CEILING_S)
                assert other.get_by_text(TOO_BIG_REASON).count() == 0   # only the sender is told
            finally:
                b.close()
    finally:
        shutdown(server, dash)
