"""Stability panel latency at rotor speeds 20, 40, 200 and 400 Hz, and sim-tick durations while
the analysis works. ``python benchmarks/bench_stability_panel.py`` (no browser).

What is timed, per change of k_p or k_g (the dashboard driven as the sim thread runs it, ticks of
20 ms): **shown** — from setting the slider's handle on the server to the first tick after which
the panel's badge handle holds the verdict *for the new values* (the run has the new value, the
worker's badge result was computed from it, and the text no longer says "updating"); viser then
sends that text to the page (the websocket hop is not timed here). **worker** — from the values'
submit to the badge result stored (the analysis child's compute plus transfer). The badge is the
first job of the fast lane; the locus image, Bode view, k_g range and RC bands follow as their own
results. **Bode** — from the same handle change to the first tick after which the "Bode / ISO"
view (app/bode_panel.py) has drawn the result computed for the new values (issue 11's target:
≤ 300 ms after a change).

The verdict (analysis/bearing/verdict.py) counts unstable poles by the argument principle with
the RC delay z^-n evaluated directly, so its cost does not grow with the delay line (≈ 1000
samples at 20 Hz); the issue's target is a median ≤ 200 ms at every speed."""

from __future__ import annotations

import socket
import statistics
import sys
import time

from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # app/ is not installed: run from the checkout

import viser

from app.dashboard import Dashboard
from app.stability import cache_key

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
    view = d.views["bearing"]
    run = d.sim.runs["bearing"]
    print("speed    shown: median     max    worker: median     max    Bode shown: median     max   changes")
    bode_worst = 0.0
    for speed in SPEEDS_HZ:
        h["speed_hz"].value = speed
        settle(d, ticks)
        shown, lat, bode = [], [], []
        for name, value in CHANGES:
            n0 = len(d.analysis.latencies)
            t0 = time.monotonic()
            h[name].value = value
            badge_seen = False
            while True:
                t = time.monotonic()
                d.sim.tick(0.02)
                ticks.append(time.monotonic() - t)
                res = d.analysis.snapshot("bearing")[0].get("badge")
                if (not badge_seen and run.values[name] == value and res is not None
                        and res.values_key == cache_key("badge", run.values)
                        and "updating for the new values" not in view.stability.badge.content):
                    shown.append(time.monotonic() - t0)
                    badge_seen = True
                if run.values[name] == value and d.bode._shown_key == cache_key("bode", run.values):
                    bode.append(time.monotonic() - t0)
                    if badge_seen:
                        break
                time.sleep(max(0.0, 0.02 - (time.monotonic() - t)))
            lat += [x for kind, x in d.analysis.latencies[n0:] if kind == "badge"]
            settle(d, ticks)      # let the other jobs (locus, bands, k_g range) finish before the next change
        h["kp"].value, h["kg"].value = 0.4, 500.0
        settle(d, ticks)
        med = statistics.median(shown)
        worst = max(worst, med)
        bode_med = statistics.median(bode)
        bode_worst = max(bode_worst, bode_med)
        print(f"{speed:5.0f} Hz  {med * 1e3:9.0f} ms {max(shown) * 1e3:7.0f} ms  "
              f"{statistics.median(lat) * 1e3:9.0f} ms {max(lat) * 1e3:7.0f} ms  "
              f"{bode_med * 1e3:13.0f} ms {max(bode) * 1e3:7.0f} ms   {len(shown)}")
    others: dict = {}
    for kind, x in d.analysis.latencies:
        others.setdefault(kind, []).append(x)
    for kind, v in others.items():
        print(f"  {kind}: median {statistics.median(v) * 1e3:.0f} ms over {len(v)}")
    print(f"sim ticks of 20 ms wall while analysing: {len(ticks)}, median {statistics.median(ticks) * 1e3:.1f} ms, "
          f"max {max(ticks) * 1e3:.1f} ms")
    print(f"worst median, slider -> verdict shown: {worst * 1e3:.0f} ms (target ≤ 200 ms)")
    print(f"worst median, slider -> Bode / ISO view shown: {bode_worst * 1e3:.0f} ms (target ≤ 300 ms)")
    d.stop()
    server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
