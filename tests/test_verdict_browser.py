"""Issue 8 in a real browser: at k_g = 950 the page shows one verdict, with RC on and with RC
off — badge, k_g locus caption and RC speed line agree (no contradicting message)."""

from __future__ import annotations

import polling
import pytest
from browsers import chromium, open_page   # skips the module without Chromium
from servers import free_port

viser = pytest.importorskip("viser")

from app.dashboard import Dashboard  # noqa: E402

CEILING_S = polling.CEILING_S


def wait_text(page, needles: tuple[str, ...], timeout: float = CEILING_S) -> str:
    body = [""]

    def shown() -> bool:
        body[0] = page.inner_text("body")
        return all(n in body[0] for n in needles)

    if not polling.wait_until(shown, timeout, 0.25):
        pytest.fail(f"page never showed {needles}; last text:\n{body[0][-3000:]}")
    return body[0]


def test_kg_950_one_verdict_with_rc_on_and_off():
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    d = Dashboard(server, preset="xu2017", start=True)
    try:
        with chromium() as browser:
            page = open_page(browser, server, until="Maglev Lab")
            h = d.views["bearing"].controls.handles
            h["kg"].value = 950.0          # the same callback as the slider
            # RC on, 200 Hz: the full loop is stable (marginal: zone D), k_g = 950 inside its range
            body = wait_text(page, ("k_g = 950 is inside", "0 < k_g < 1392.2", "marginal",
                                    "ISO zone D", "93.3–400 Hz"))
            assert "is outside" not in body and "unstable at" not in body and "**unstable**" not in body
            badge = page.get_by_text("sensitivity peak 20.0 dB (ISO zone D)").first
            assert badge.is_visible()
            # RC off: the PID + C_g loop is unstable; badge and caption say so together
            h["enable_rc"].value = False
            body = wait_text(page, ("k_g = 950 is outside", "0 < k_g < 914.1", "unstable",
                                    "pole at 50.2 Hz grows at 2.99 1/s"))
            assert "is inside" not in body and "marginal" not in body
    finally:
        d.stop()
        server.stop()
