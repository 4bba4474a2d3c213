"""Screenshot of the standards report (``maglev report xu2017 --format html``) for docs/:
``python tools/report_screenshot.py [HTML] [--out docs/report-xu2017.png] [--full]``.

Without HTML the report of xu2017 is made first. Headless Debian Chromium (the launch flags of
tests/browsers.py), opened from a ``file://`` URL (the report is one self-contained file).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("html", nargs="?", type=Path)
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "report-xu2017.png")
    ap.add_argument("--full", action="store_true", help="the whole page, not the first 1280×1800 px")
    a = ap.parse_args()
    html = a.html
    if html is None:
        html = Path(tempfile.mkdtemp()) / "report.html"
        subprocess.run([sys.executable, "-m", "maglev_core.cli", "report", "xu2017", "--format", "html",
                        "-o", str(html)], check=True, cwd=ROOT)
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        pg = b.new_page(viewport={"width": 1100, "height": 1800})
        pg.goto(html.resolve().as_uri())
        pg.wait_for_load_state("load")
        pg.screenshot(path=str(a.out), full_page=a.full)
        b.close()
    print(f"wrote {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
