"""Issue 8 in a real browser: at k_g = 950 the page shows one verdict, with RC on and with RC
off — badge, k_g locus caption and RC speed line agree (no contradicting message)."""

from __future__ import annotations

import socket
import time
from pathlib import Path

import pytest

viser = pytest.importorskip("viser")
playwright = pytest.importorskip("playwright.sync_api")

from app.dashboard import Dashboard  # noqa: E402

CHROMIUM = Path("/usr/bin/chromium")
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
CEILING_S = 120.0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_text(page, needles: tuple[str, ...], timeout: float = CEILING_S) -> str:
    t0 = time.monotonic()
    body = ""
    while time.monotonic() - t0 < timeout:
        body = page.inner_text("body")
        if all(n in body for n in needles):
            return body
        time.sleep(0.25)
    pytest.fail(f"page never showed {needles}; last text:\n{body[-3000:]}")


@pytest.mark.skipif(not CHROMIUM.exists(), reason="needs /usr/bin/chromium")
def test_kg_950_one_verdict_with_rc_on_and_off():
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    d = Dashboard(server, preset="xu2017", start=True)
    try:
        with playwright.sync_playwright() as p:
            browser = p.chromium.launch(executable_path=str(CHROMIUM), args=ARGS)
            try:
                page = browser.new_page(viewport={"width": 1400, "height": 1000})
                page.goto(f"http://127.0.0.1:{server.get_port()}/")
                page.get_by_text("Maglev Lab").first.wait_for(timeout=CEILING_S * 1000)
                h = d.views["bearing"].controls.handles
                h["kg"].value = 950.0          # the same callback as the slider
                # RC on, 200 Hz: the full loop is stable (marginal: zone D), k_g = 950 inside its range
                body = wait_text(page, ("k_g = 950 is inside", "0 < k_g < 1392.2", "marginal",
                                        "ISO zone D", "93.3–400.0 Hz"))
                assert "is outside" not in body and "unstable at" not in body and "**unstable**" not in body
                badge = page.get_by_text("sensitivity peak 20.0 dB (ISO zone D)").first
                assert badge.is_visible()
                # RC off: the PID + C_g loop is unstable; badge and caption say so together
                h["enable_rc"].value = False
                body = wait_text(page, ("k_g = 950 is outside", "0 < k_g < 914.1", "unstable",
                                        "pole at 50.2 Hz grows at 2.99 1/s"))
                assert "is inside" not in body and "marginal" not in body
            finally:
                browser.close()
    finally:
        d.stop()
        server.stop()
