"""The dashboard's 25 × 25 parameter map (app/map_panel.py): seconds from the request to the
result, as the panel's worker computes it (target ≤ 5 s).

Prints, for the xu2017 (k_g, k_rc) map around the preset (±50 %):
* the first map: starting the worker process (spawned: imports, kernel load) plus the map;
* the next maps (the process is running), each a fresh computation (another span), best of 3;
* the same with 2 worker processes (the rows split between them);
* the load average (the machine is shared: figures move with it).

Run: ``python benchmarks/bench_live_map.py`` (about a minute).
"""

from __future__ import annotations

import os
import time
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # app/ is not installed: run from the checkout

from app.map_panel import MapWorker
from maglev_core.bearing.params import SPACE
from maglev_core.presets import load_preset
from maglev_core.sweep import live_map


def _load() -> str:
    return " ".join(f"{x:.1f}" for x in os.getloadavg())


def one(worker: MapWorker, values: dict, span: float) -> tuple[float, live_map.MapResult]:
    xs = live_map.axis_values(SPACE, "kg", values["kg"], span)
    ys = live_map.axis_values(SPACE, "krc", values["krc"], span)
    serial = worker.serial
    t0 = time.monotonic()
    worker.request("bearing", values, "kg", xs, "krc", ys, "metrics.after.power_W",
                   (SPACE["kg"].label, SPACE["krc"].label, "supply power [W]"))   # (and its picture)
    while worker.serial == serial:
        time.sleep(0.005)
    if worker.error:
        raise RuntimeError(worker.error)
    return time.monotonic() - t0, worker.result


def main() -> None:
    values = dict(load_preset("xu2017").values)
    print(f"load average before: {_load()} (2 cores, shared)")
    for n_workers in (1, 2):
        w = MapWorker(workers=n_workers)
        try:
            t_first, res = one(w, values, 0.5)
            warm = [one(w, values, s)[0] for s in (0.25, 0.5, 1.0)]
        finally:
            w.stop()
        n = res.value.size
        print(f"{n_workers} worker process{'es' if n_workers > 1 else ''}: first map {t_first:.2f} s "
              f"(of which starting the process {w.started_s:.2f} s); next maps {min(warm):.2f} s best "
              f"(each: {', '.join(f'{t:.2f}' for t in warm)}) for {n} runs (target ≤ 5 s)  [load {_load()}]")
    print(f"load average after: {_load()}")


if __name__ == "__main__":
    main()
