"""The dashboard's *standards report (HTML)* button in a real browser (issue 27): a click shows the
child's progress in the tab, the HTML arrives as a download, and the downloaded page, opened
from a file:// URL with no server, shows the ISO zone and margins `maglev report` computes."""

from __future__ import annotations

from browsers import CEILING_MS, CEILING_S, open_page, wait_until   # skips the module without Chromium

from maglev_core import report


def test_report_button_downloads_the_standards_report(live, browser, tmp_path):
    server, dash = live
    assert wait_until(lambda: dash.analysis.lanes[1].ready.is_set(), CEILING_S)
    pg = open_page(browser, server)
    try:
        button = pg.get_by_role("button", name="standards report (HTML)")
        if not button.is_visible():          # the "view" folder starts collapsed
            pg.get_by_text("view", exact=True).first.click()
        with pg.expect_download(timeout=CEILING_MS) as info:
            button.click()
            pg.get_by_text("preparing the standards report…").first.wait_for(timeout=CEILING_MS)
        download = info.value
        assert download.suggested_filename == "xu2017_standards_report.html"
        html = tmp_path / download.suggested_filename
        download.save_as(str(html))          # before the page closes (its artefacts go with it)
        values = dash.runs["bearing"].values
    finally:
        pg.close()
    rep = report.report_dict("xu2017", "bearing", values)
    view = browser.new_page()
    try:
        view.goto(html.as_uri())
        view.get_by_text("Standards report: xu2017 (bearing)").wait_for(timeout=CEILING_MS)
        row = view.locator("table").first.locator("tbody tr").first
        cells = [c.strip() for c in row.locator("td").all_text_contents()]
        a = rep["axes"][0]
        assert cells[0] == "x" and cells[4] == a["iso_zone"] == "C"
        assert cells[2] == f"{a['sensitivity_peak_db']:.2f} dB" and cells[7] == f"{a['phase_deg']:.1f} °"
        imgs = view.locator("img")
        assert imgs.count() == 3
        assert all(view.evaluate("(i) => i.naturalWidth > 300", imgs.nth(k).element_handle()) for k in range(3))
    finally:
        view.close()
