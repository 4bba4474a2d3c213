"""Stability panel latency: slider change -> verdict (the badge's result, worker time from the
submit to the stored result) at rotor speeds 20, 40, 200 and 400 Hz, and sim-tick durations
while the analysis works. ``python benchmarks/bench_stability_panel.py`` (no browser).

The verdict (analysis/bearing/verdict.py) counts unstable poles by the argument principle with
the RC delay z^-n evaluated directly, so its cost does not grow with the delay line (≈ 1000
samples at 20 Hz); the issue's target is a median ≤ 200 ms at every speed."""

from __future__ import annotations

import socket
import statistics
import sys
import time

import viser

from app.dashboard import Dashboard

SPEEDS_HZ = (20.0, 40.0, 200.0, 400.0)
CHANGES = [("kp", 0.40 + 0.01 * j) for j in range(1, 6)] + [("kg", 450.0 + 20 * j) for j in range(5)]


def settle(d: Dashboard, ticks: list) -> None:
    while not d.analysis.wait_idle("bearing", 0.0):
        t = time.monotonic()
        d.sim.tick(0.02)
        ticks.append(time.monotonic() - t)
        time.sleep(max(0.0, 0.02 - (time.monotonic() - t)))


def main() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    d = Dashboard(server, preset="xu2017", start=False)
    t0 = time.monotonic()
    d.analysis.start()
    d.analysis.ready.wait(120)
    print(f"analysis process ready {time.monotonic() - t0:.2f} s after start")
    d.sim.tick(0.01)
    d.analysis.wait_idle("bearing", 120)
    h = d.views["bearing"].controls.handles
    ticks: list = []
    worst = 0.0
    print("speed   slider -> verdict (badge)   median    max   changes")
    for speed in SPEEDS_HZ:
        h["speed_hz"].value = speed
        settle(d, ticks)
        lat = []
        for name, value in CHANGES:
            h[name].value = value
            n0 = len(d.analysis.latencies)
            while True:
                t = time.monotonic()
                d.sim.tick(0.02)
                ticks.append(time.monotonic() - t)
                new = [x for kind, x in d.analysis.latencies[n0:] if kind == "badge"]
                if new:
                    lat += new
                    break
                time.sleep(max(0.0, 0.02 - (time.monotonic() - t)))
            settle(d, ticks)      # let the slow lane (bands, k_g range) finish before the next change
        h["kp"].value, h["kg"].value = 0.4, 500.0
        settle(d, ticks)
        med = statistics.median(lat)
        worst = max(worst, med)
        print(f"{speed:5.0f} Hz {'':22} {med * 1e3:6.0f} ms {max(lat) * 1e3:6.0f} ms   {len(lat)}")
    others: dict = {}
    for kind, x in d.analysis.latencies:
        others.setdefault(kind, []).append(x)
    for kind, v in others.items():
        print(f"  {kind}: median {statistics.median(v) * 1e3:.0f} ms over {len(v)}")
    print(f"sim ticks of 20 ms wall while analysing: {len(ticks)}, median {statistics.median(ticks) * 1e3:.1f} ms, "
          f"max {max(ticks) * 1e3:.1f} ms")
    print(f"worst median {worst * 1e3:.0f} ms (target ≤ 200 ms)")
    d.stop()
    server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
