"""CSV export benchmark (not a test): the simulation's real-time factor while the recorded
traces (5 s of every channel at the full rate) are formatted and sent, against the same
length of time without an export. Issue 10's target: ≥ 0.95× real time during an export.

    python benchmarks/bench_export.py [--repeats 5]

The sim thread runs for real (1×, 20 kHz); the export is the one the page's button starts
(app/export.py: the sim thread snapshots, the exporter thread formats and sends).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import viser  # noqa: E402

from app.dashboard import Dashboard  # noqa: E402


def window(dash, seconds: float) -> float:
    sim = dash.runs["bearing"].sim
    s0, w0 = sim.t_s, time.monotonic()
    time.sleep(seconds)
    return (sim.t_s - s0) / (time.monotonic() - w0)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    dash = Dashboard(server, preset="xu2017", start=True)
    dash.exporter.min_interval_s = 0.0
    try:
        time.sleep(6.0)                      # the 5 s recording fills
        rows = []
        for _ in range(a.repeats):
            sim = dash.runs["bearing"].sim
            s0, w0 = sim.t_s, time.monotonic()
            dash.sim.command("export", None)
            while dash.last_export is None or dash.exporter.exports <= len(rows):
                time.sleep(0.005)
            dash.exporter.wait_idle(60)
            wall = time.monotonic() - w0
            during = (sim.t_s - s0) / wall
            base = window(dash, wall)
            rows.append((wall, during, base, len(dash.last_export[1]) / 1e6))
            print(f"export {rows[-1][3]:.1f} MB in {wall:.2f} s: {during:.3f}× real time during it, "
                  f"{base:.3f}× over the same time without", flush=True)
        print(f"min real-time factor during an export: {min(r[1] for r in rows):.3f}× "
              f"(without: {min(r[2] for r in rows):.3f}×); median export time "
              f"{sorted(r[0] for r in rows)[len(rows) // 2]:.2f} s")
    finally:
        dash.stop()
        server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
