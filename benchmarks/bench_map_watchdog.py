"""The parameter map's watchdog (app/map_panel.py ``MapWorker``, issue 20): how long a map takes
after one of its worker processes is killed (SIGKILL) between maps, and after one is stopped
(SIGSTOP) in the middle of a map. Not a test (tests/test_map_watchdog.py checks the behaviour).

    python benchmarks/bench_map_watchdog.py [--n 3]

Prints, per case, the seconds from the request to the result, the watchdog's note and the load.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from app.map_panel import MapWorker  # noqa: E402
from maglev_core.presets import load_preset  # noqa: E402
from maglev_core.sweep import live_map  # noqa: E402
from maglev_core.systems import get_system  # noqa: E402

#: the picture's axis and colour-bar labels (the worker draws the map's picture too)
LABELS = ("k_g", "k_rc", "supply power [W]")


def timed_map(w: MapWorker, args: tuple, signal_mid_map: int | None = None, ceiling_s: float = 600.0) -> float:
    serial, t0 = w.serial, time.monotonic()
    w.request(*args)
    if signal_mid_map is not None:
        while w.state != "computing":
            time.sleep(0.005)
        os.kill(w.pids()[0], signal_mid_map)
    while w.serial == serial and time.monotonic() - t0 < ceiling_s:
        time.sleep(0.01)
    return time.monotonic() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=3, help="grid points per axis")
    n = ap.parse_args().n
    values = dict(load_preset("xu2017").values, duration_s=10.0)   # seconds of CPU per map
    space = get_system("bearing").space
    args = ("bearing", values, "kg", live_map.axis_values(space, "kg", values["kg"], 0.5, n),
            "krc", live_map.axis_values(space, "krc", values["krc"], 0.5, n), "metrics.after.power_W", LABELS)
    w = MapWorker()
    try:
        print(f"first map (starts the processes): {timed_map(w, args):.1f} s; warm: {timed_map(w, args):.1f} s")
        os.kill(w.pids()[0], signal.SIGKILL)
        print(f"kill -9 between maps, next map: {timed_map(w, args):.1f} s; error {w.error}; "
              f"restarts {w.restarts}")
        print(f"SIGSTOP mid-map, that map: {timed_map(w, args, signal.SIGSTOP):.1f} s; error {w.error}; "
              f"note: {w.note}")
        print(f"load average {os.getloadavg()[0]:.1f}")
    finally:
        w.stop()


if __name__ == "__main__":
    main()
