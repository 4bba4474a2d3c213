"""Typed value -> plot latency, A/B on one server (not a test): pages alternate between viser's
4x MSAA forced back on (as before app/software_gl.py), the page as served (no MSAA on software
WebGL) and the 3D canvas hidden, so the three share the same load. Latency is timed as in
bench_dashboard.py: from the server taking the typed value (after the 1 s typing pause) to the
page's displacement chart showing the new unbalance.

    ROUNDS=2 python benchmarks/bench_latency_ab.py
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_dashboard as B  # noqa: E402  (sets this run's own numba cache)
import bench_frame_cost as F  # noqa: E402
from playwright.sync_api import sync_playwright  # noqa: E402

from app.server import shutdown, start  # noqa: E402

def main() -> None:
    server, dash = start(port=B.free_port())
    with sync_playwright() as p:
        br = p.chromium.launch(executable_path="/usr/bin/chromium", args=B.ARGS)
        for rnd in range(int(os.environ.get("ROUNDS", "2"))):
            for name, js in (("4x MSAA (before)", F.MSAA_JS), ("no MSAA (now)", ""), ("3D hidden", "")):
                pg = br.new_page(viewport={"width": 1400, "height": 1000})
                pg.add_init_script(B.INIT_JS + js)
                pg.goto(f"http://127.0.0.1:{server.get_port()}/")
                pg.get_by_text("· running ·").first.wait_for(timeout=120000)
                pg.get_by_role("tab", name="plots").click()
                time.sleep(3)
                if name == "3D hidden":
                    pg.evaluate(B.HIDE_3D_JS)
                l = sorted(B.typed_to_plot(pg, dash)[0])
                print(f"{name:18s} typed -> plot {[round(1000 * x) for x in l]} ms, median {1000 * l[len(l) // 2]:.0f} ms; load {os.getloadavg()[0]:.1f}", flush=True)
                pg.close()
        br.close()
    shutdown(server, dash)


if __name__ == "__main__":
    main()
