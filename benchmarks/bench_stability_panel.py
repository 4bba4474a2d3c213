"""Stability panel latency: slider change -> badge result (worker time), and sim-tick durations
while the analysis works. ``python benchmarks/bench_stability_panel.py`` (no browser)."""

from __future__ import annotations

import socket
import statistics
import time

import viser

from app.dashboard import Dashboard


def main() -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    d = Dashboard(server, preset="xu2017", start=False)
    t0 = time.monotonic()
    d.analysis.start()
    d.analysis.ready.wait(60)
    print(f"analysis process ready {time.monotonic() - t0:.2f} s after start")
    d.sim.tick(0.01)
    d.analysis.wait_idle("bearing", 60)
    h = d.views["bearing"].controls.handles
    badge, ticks = [], []
    for k, (name, value) in enumerate([("kp", 0.40 + 0.01 * j) for j in range(1, 11)]
                                      + [("kg", 450.0 + 20 * j) for j in range(10)]
                                      + [("krc", 0.7 + 0.05 * j) for j in range(5)]):
        h[name].value = value
        n0 = len(d.analysis.latencies)
        while not d.analysis.wait_idle("bearing", 0.0) or len(d.analysis.latencies) == n0 or k == -1:
            t = time.monotonic()
            d.sim.tick(0.02)
            ticks.append(time.monotonic() - t)
            time.sleep(max(0.0, 0.02 - (time.monotonic() - t)))
        badge += [lat for kind, lat in d.analysis.latencies[n0:] if kind == "badge"]
    print(f"badge latency (submit -> result, {len(badge)} changes): median {statistics.median(badge) * 1e3:.0f} ms, "
          f"max {max(badge) * 1e3:.0f} ms")
    others = {}
    for kind, lat in d.analysis.latencies:
        others.setdefault(kind, []).append(lat)
    for kind, v in others.items():
        print(f"  {kind}: median {statistics.median(v) * 1e3:.0f} ms over {len(v)}")
    print(f"sim ticks of 20 ms wall while analysing: {len(ticks)}, median {statistics.median(ticks) * 1e3:.1f} ms, "
          f"max {max(ticks) * 1e3:.1f} ms")
    d.stop()
    server.stop()


if __name__ == "__main__":
    main()
