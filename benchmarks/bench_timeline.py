"""The timeline's cost (issue 27): memory with the timeline full, and the sim thread's real-time
factor and publish rate with and without it.

1. **memory**: the bearing (xu2017, 10 channels at 20 kHz) simulated for ``--sim-minutes``
   (default 10) of simulated time into a TraceBuffer + Timeline as the sim thread feeds them
   (chunks of one 30 Hz tick at 1×): ``Timeline.nbytes`` against the stated bound
   (:data:`app.timeline.MAX_BYTES`), and this process's RSS after the first minute (timeline
   full) and at the end;
2. **cost per tick**: ``Timeline.record`` against ``Simulator.advance`` for the same chunk;
3. **per tab**: one tab's :class:`app.timeline_panel.TabTimeline` per frame, live, paused and
   replaying (stand-in handles: the sim thread's Python work, not the messages);
4. **dashboard**: a started dashboard without a browser (its sim thread at 1×, publishing),
   ``--seconds`` (default 20) each with the timeline recording and with ``record`` a no-op,
   alternated twice: real-time factor and ticks per second from ``SimThread.stats()``.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_timeline.py [--sim-minutes 10] [--seconds 20]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def rss_mb() -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def memory(sim_minutes: float) -> None:
    from app.buffer import TraceBuffer
    from app.timeline import MAX_BYTES, Timeline
    from maglev_core.presets import load_preset
    from maglev_core.systems import get_system

    p = load_preset("xu2017")
    sim = get_system(p.system).Simulator(p.values)
    buf = TraceBuffer(int(5.0 / sim.dt_s))
    tl = Timeline(buf, sim.dt_s)
    chunk = int(round(1 / 30 / sim.dt_s))
    n_ticks = int(sim_minutes * 60 * 30)
    rss_full = None
    t_adv = t_rec = 0.0
    peak = 0
    for k in range(n_ticks):
        t0 = time.perf_counter()
        tr = sim.advance(chunk)
        t1 = time.perf_counter()
        buf.append(tr)
        tl.record(tr, sim.status())
        t2 = time.perf_counter()
        t_adv += t1 - t0
        t_rec += t2 - t1
        peak = max(peak, tl.nbytes)
        if k == 61 * 30:
            rss_full = rss_mb()
    print(f"memory: {sim_minutes:g} min simulated (xu2017, {len(tr)} channels, {1 / sim.dt_s:.0f} Hz): timeline "
          f"{tl.nbytes / 1e6:.1f} MB held, peak {peak / 1e6:.1f} MB (bound {MAX_BYTES / 1e6:.0f} MB: "
          f"{'held' if peak <= MAX_BYTES else 'EXCEEDED'}; plan {tl.plan.decimation} samples/bin, {tl.plan.bins} bins, "
          f"full rate {tl.plan.full_rate_bytes / 1e6:.1f} MB + envelope {tl.plan.envelope_bytes / 1e6:.1f} MB); "
          f"RSS after 61 s {rss_full:.0f} MB, at the end {rss_mb():.0f} MB; marks held {len(tl.marks)}")
    print(f"cost per tick ({chunk} samples): advance {1e6 * t_adv / n_ticks:.0f} µs, buffer + timeline "
          f"{1e6 * t_rec / n_ticks:.0f} µs ({100 * t_rec / t_adv:.1f} % of advance; "
          f"{100 * 30 * t_rec / n_ticks:.2f} % of a core at 30 ticks/s)")


class _Handle:
    """A stand-in for a viser handle (attributes are what the panel writes)."""

    def __init__(self, **kw):
        self.__dict__.update(kw)

    def on_click(self, cb):
        self.cb = cb

    on_update = on_click

    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False


class _Gui:
    def add_folder(self, *a, **kw):
        return _Handle()

    def add_markdown(self, content):
        return _Handle(content=content)

    def add_button(self, label, **kw):
        return _Handle(label=label)

    def add_slider(self, label, lo, hi, step, value, **kw):
        return _Handle(value=value)

    def add_dropdown(self, label, options, initial_value=None):
        return _Handle(value=initial_value)

    def add_uplot(self, **kw):
        return _Handle(data=kw["data"])


def tab_cost() -> None:
    """Sim-thread time of one tab's timeline per frame: live, paused, replaying (stand-in handles)."""
    import numpy as np

    from app.buffer import TraceBuffer
    from app.timeline import Timeline
    from app.timeline_panel import TabTimeline

    dt = 5e-5
    buf = TraceBuffer(int(5.0 / dt))
    tl = Timeline(buf, dt)
    for k0 in range(0, int(70 / dt), 667):
        k = np.arange(k0, k0 + 667)
        tr = {"t_s": k * dt, **{f"c{j}": np.sin(k * dt * (j + 1)) for j in range(5)},
              "ix_A": np.sin(k * dt), "iy_A": np.cos(k * dt), "x_um": k * 0.0, "y_um": k * 0.0, "contact": k * 0.0}
        buf.append(tr)
        tl.record(tr)
    client = type("C", (), {"client_id": 1, "gui": _Gui()})()
    tab = TabTimeline(client, "bearing")
    out = []
    for label, setup in (("live", None), ("paused", "pause"), ("replaying 0.1×", "replay")):
        if setup == "pause":
            tab.req.set(pause=True)
        if setup == "replay":          # from 3 s before the pause (full rate): it stays a replay
            tab.req.set(offset_s=-3.0)
            tab.update(tl, 1000.0)
            tab.req.set(replay=True)
        t0 = time.perf_counter()
        n = 300
        for j in range(n):
            tab.update(tl, 1000.0 + j / 30)
        assert (tab.play is not None) == (setup == "replay")
        out.append(f"{label} {1e6 * (time.perf_counter() - t0) / n:.0f} µs")
    print("one tab's timeline per frame: " + ", ".join(out))


def dashboard(seconds: float) -> None:
    import viser

    from app import timeline
    from app.dashboard import Dashboard

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    d = Dashboard(server, preset="xu2017", start=True)
    real = timeline.Timeline.record
    rows = {"with timeline": [], "without": []}
    try:
        time.sleep(3.0)
        for _ in range(2):
            for label in ("with timeline", "without"):
                timeline.Timeline.record = real if label == "with timeline" else (lambda self, tr, st=None: None)
                time.sleep(2.0)                     # the stats' 3 s window fills with this setting
                samples = []
                end = time.monotonic() + seconds
                while time.monotonic() < end:
                    time.sleep(1.0)
                    s = d.sim.stats()
                    samples.append((s["real_time_factor"], s["ticks_per_s"]))
                rows[label] += samples
    finally:
        timeline.Timeline.record = real
        d.stop()
        server.stop()
    for label, samples in rows.items():
        rtf = [a for a, _ in samples]
        tps = [b for _, b in samples]
        print(f"dashboard {label}: real-time factor mean {statistics.mean(rtf):.4f} (min {min(rtf):.4f}), "
              f"ticks/s mean {statistics.mean(tps):.2f} (min {min(tps):.2f}) over {len(samples)} s")
    a, b = (statistics.mean(t for _, t in rows[k]) for k in rows)
    print(f"publish rate with / without: {100 * (a / b - 1):+.2f} %; load {os.getloadavg()[0]:.1f}")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sim-minutes", type=float, default=10.0)
    ap.add_argument("--seconds", type=float, default=20.0)
    a = ap.parse_args()
    memory(a.sim_minutes)
    tab_cost()
    dashboard(a.seconds)
    return 0


if __name__ == "__main__":
    sys.exit(main())
