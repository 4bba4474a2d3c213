"""What one update of the plots panel's orbit chart costs the server (not a test).

    python benchmarks/bench_orbit.py [--root DIR] [--updates 200]

``--root`` is a checkout whose ``app`` to measure (default: this one), e.g. an older commit's
worktree, which has the orbit chart in ``app.plots`` (a 180 px image without tick numbers) and
no presentation size. The chart is built on a real ``viser.ViserServer`` (no browser: the
figure is the server's work per update, i.e. drawing, PNG encoding and queueing the message).
Input: the window's orbit as the bearing draws it (20 kHz, a 200 Hz orbit of 10 µm p-p around
x = y = 60 µm, with noise), for the plot windows 0.05 / 0.2 / 1 s. The dashboard updates the
chart every 3rd frame (10 times a second at 30 frames/s).

Prints per case: CPU ms per update (the whole process, every thread: ``time.process_time``),
the PNG bytes per update, the image size, and the share of one core at 10 updates/s.
Say the load (``uptime``) with the figures.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import time
from pathlib import Path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=str(Path(__file__).resolve().parents[1]))
    ap.add_argument("--updates", type=int, default=200)
    args = ap.parse_args()
    sys.path.insert(0, args.root)
    import numpy as np
    import viser

    try:
        OrbitScope = importlib.import_module("app.orbit_chart").OrbitScope
    except ModuleNotFoundError:
        OrbitScope = importlib.import_module("app.plots").OrbitScope
    where = importlib.import_module(OrbitScope.__module__).__file__
    print(f"OrbitScope from {where}; load {os.getloadavg()[0]:.1f} (1 min)")
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    rng = np.random.default_rng(0)
    try:
        print(f"{'window':>7} {'look':>8} {'image':>9} {'CPU ms/update':>14} {'bytes/update':>13} {'core @10/s':>10}")
        for window_s in (0.05, 0.2, 1.0):
            t = np.arange(0, window_s, 5e-5)
            x = 60 + 5 * np.cos(2 * np.pi * 200 * t) + 0.05 * rng.standard_normal(len(t))
            y = 60 + 5 * np.sin(2 * np.pi * 200 * t) + 0.05 * rng.standard_normal(len(t))
            for big in (False, True):
                orbit = OrbitScope(server.gui, limit_um=180.0)
                if big and not hasattr(orbit, "style"):
                    continue
                if big:
                    orbit.style(True)
                orbit.update(x, y)                   # the view settles, the background is cached
                sizes, cpu = [], 0.0
                for k in range(args.updates):
                    xs, ys = x + 1e-3 * k, y         # a new frame each time (the trail moves a little)
                    c0 = time.process_time()
                    orbit.update(xs, ys)
                    cpu += time.process_time() - c0
                    sizes.append(len(orbit.handle._data))
                ms = 1e3 * cpu / args.updates
                img = orbit.image if hasattr(orbit, "pixels") else orbit.handle.image
                shape = f"{img.shape[1]}×{img.shape[0]}"
                print(f"{window_s:>6g}s {'present' if big else 'normal':>8} {shape:>9} {ms:>14.2f} "
                      f"{np.mean(sizes):>13,.0f} {ms / 100:>9.1%}")
                orbit.handle.remove()
    finally:
        server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
