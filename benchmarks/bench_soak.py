"""Soak benchmark (not a test): the dashboard under hours-like use, bounded in time.

Phases (defaults as issue 10 asks; every phase is bounded by its flag):

1. ``--tabs 3`` headless Chromium tabs for ``--minutes 10``;
2. ``--many-tabs 10`` tabs for ``--many-seconds 60``;
3. ``--hostile-seconds 60`` of hostile clients beside the tabs (issue 20), each in its own
   process (so this process's RSS is the server's): a *slow consumer* that opens a new
   connection every 5.5 s, asks for a CSV export on it and never reads anything (the old
   connections stay open, unread), and an *upload flood* that announces 200 MB uploads to the
   "load setup" control and sends 1 MB parts as fast as it can. Stated bound: the server's RSS
   stays under its value at the phase's start plus :data:`HOSTILE_BOUND_MB` (exports in flight,
   ``app.export.MAX_IN_FLIGHT_BYTES``, plus one export being formatted, plus the open uploads,
   ``app.message_gate.MAX_TRANSFERS`` × 1 MB, plus 20 MB of allocator slack); printed: held or not;
4. one more browser *process* with one tab, killed with SIGKILL (a crashed browser);
   then every tab closes and the server is left alone for ``--rest-seconds 20``.

Printed per phase: real-time factor of the sim thread (min and mean of 1 s samples), CPU
share of the server process (this process: the browsers are separate processes), RSS at the
start and end and its slope (MB/min, least squares over the phase), per-tab update rate
(websocket frames received per second by each page), the number of viser clients; after
the killed browser and after every tab closed: clients left and RSS.

    python benchmarks/bench_soak.py [--minutes 10] [--many-seconds 60] [--tabs 3] [--many-tabs 10]
                                    [--hostile-seconds 60] [--only-hostile]

The machine is shared: the defaults take ~12 minutes of two cores' worth of Chromium. Shorter
runs (``--minutes 1 --many-seconds 30``) show the same figures with less confidence in the
slope.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from playwright.sync_api import sync_playwright  # noqa: E402

from app import export, message_gate, viser_private  # noqa: E402
from app.timeline import MAX_BYTES  # noqa: E402
from app.server import shutdown, start  # noqa: E402

#: the RSS the hostile phase may add (MB): exports in flight + one being formatted (~11 MB for
#: 5 s of traces) + open uploads + 20 MB of allocator slack
HOSTILE_BOUND_MB = export.MAX_IN_FLIGHT_BYTES / 1e6 + 11 + message_gate.MAX_TRANSFERS * 1 + 20

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]
CHROMIUM = "/usr/bin/chromium"


def rss_mb(pid: int | None = None) -> float:
    with open(f"/proc/{pid or os.getpid()}/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def cpu_s() -> float:
    t = os.times()
    return t.user + t.system


def slope_per_min(samples: list[tuple[float, float]]) -> float:
    if len(samples) < 2:
        return float("nan")
    n = len(samples)
    mt = sum(t for t, _ in samples) / n
    mv = sum(v for _, v in samples) / n
    den = sum((t - mt) ** 2 for t, _ in samples)
    return 60.0 * sum((t - mt) * (v - mv) for t, v in samples) / den if den else float("nan")


class Tab:
    def __init__(self, browser, url: str):
        self.page = browser.new_page(viewport={"width": 1000, "height": 700})
        self.page.set_default_timeout(180_000)
        self.frames = 0
        self.page.on("websocket", lambda ws: ws.on("framereceived", self._count))
        self.page.goto(url)
        self.page.get_by_text(re.compile(r"· running ·")).first.wait_for()

    def _count(self, _payload) -> None:
        self.frames += 1

    def close(self) -> None:
        self.page.close()


def phase(name: str, dash, server, tabs: list[Tab], seconds: float) -> dict:
    rss, rtf = [], []
    f0 = [t.frames for t in tabs]
    c0, w0 = cpu_s(), time.monotonic()
    end = w0 + seconds
    while time.monotonic() < end:
        time.sleep(1.0)
        for t in tabs:        # let Playwright deliver the pages' websocket events
            t.page.evaluate("1")
        now = time.monotonic()
        rss.append((now - w0, rss_mb()))
        rtf.append(dash.sim.stats()["real_time_factor"])
    wall = time.monotonic() - w0
    rates = [(t.frames - f) / wall for t, f in zip(tabs, f0)]
    out = {
        "phase": name, "tabs": len(tabs), "seconds": round(wall, 1),
        "rtf_min": min(rtf), "rtf_mean": sum(rtf) / len(rtf),
        "cpu_pct_of_core": 100 * (cpu_s() - c0) / wall,
        "rss_start_mb": rss[0][1], "rss_end_mb": rss[-1][1], "rss_max_mb": max(v for _, v in rss),
        "rss_slope_mb_per_min": slope_per_min(rss),
        "tab_update_hz_min": min(rates) if rates else float("nan"),
        "tab_update_hz_mean": sum(rates) / len(rates) if rates else float("nan"),
        "clients": len(server.get_clients()),
    }
    tl = dash.runs[dash.sim.active].timeline          # issue 27: the timeline, full after its 60 s
    if tl is not None and tl.span() is not None:
        lo, hi = tl.span()
        out |= {"timeline_held_s": hi - lo, "timeline_mb": tl.nbytes / 1e6, "timeline_bound_mb": MAX_BYTES / 1e6}
    print(" ".join(f"{k}={v:.3g}" if isinstance(v, float) else f"{k}={v}" for k, v in out.items()), flush=True)
    return out


CAMERA = {"type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [0.2, -0.3, 0.2],
          "image_height": 700, "image_width": 1000, "fov": 1.0, "near": 0.01, "far": 100.0,
          "look_at": [0.0, 0.0, 0.0], "up_direction": [0.0, 0.0, 1.0]}


def _connect(port: int, max_queue: int | None):
    import msgspec
    import viser
    from websockets.sync.client import connect

    ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"], max_size=None,
                 ping_interval=None, max_queue=max_queue, origin=f"http://127.0.0.1:{port}")
    ws.send(msgspec.msgpack.encode(CAMERA))
    return ws


def slow_consumer(port: int, export_uuid: str, seconds: float, every_s: float = 5.5) -> None:
    """A new connection every ``every_s``, an export asked on each, nothing ever read (the
    client's incoming queue holds one frame, so its socket stops being read)."""
    import msgspec

    open_ = []
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        ws = _connect(port, max_queue=1)
        ws.send(msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": export_uuid, "updates": {"value": True}}))
        open_.append(ws)
        time.sleep(every_s)
    for ws in open_:
        ws.close()


def upload_flood(port: int, upload_uuid: str, seconds: float) -> None:
    """200 MB uploads to "load setup" announced, 1 MB parts sent as fast as they go."""
    import msgspec

    ws = _connect(port, max_queue=None)
    part = os.urandom(1_000_000)
    end, k = time.monotonic() + seconds, 0
    while time.monotonic() < end:
        tid = f"flood-{k}"
        ws.send(msgspec.msgpack.encode({"type": "FileTransferStartUpload", "source_component_uuid": upload_uuid,
                                        "transfer_uuid": tid, "filename": "flood.toml", "mime_type": "text/plain",
                                        "part_count": 200, "size_bytes": 200_000_000}))
        for i in range(200):
            ws.send(msgspec.msgpack.encode({"type": "FileTransferPart", "source_component_uuid": upload_uuid,
                                            "transfer_uuid": tid, "part_index": i, "content": part}))
            try:
                while True:
                    ws.recv(timeout=0)      # read what the server says (its notes), never fall behind
            except TimeoutError:
                pass
            if time.monotonic() >= end:
                break
        k += 1
    ws.close()


def hostile_phase(dash, server, tabs: list, seconds: float) -> dict:
    port = server.get_port()
    ctx = multiprocessing.get_context("spawn")
    kids = [ctx.Process(target=slow_consumer, args=(port, viser_private.uuid_of(dash.controls.export), seconds)),
            ctx.Process(target=upload_flood, args=(port, viser_private.uuid_of(dash.setup.upload), seconds))]
    gate = server.message_gate
    e0, r0 = dash.exporter.exports, dash.exporter.refused
    rss0 = rss_mb()
    for k in kids:
        k.start()
    out = phase("hostile", dash, server, tabs, seconds)
    for k in kids:
        k.join(60)
        if k.is_alive():
            k.kill()
    bound = rss0 + HOSTILE_BOUND_MB
    print(f"hostile: exports sent {dash.exporter.exports - e0}, refused {dash.exporter.refused - r0}; "
          f"upload messages refused {gate.refused['FileTransferStartUpload'] + gate.refused['FileTransferPart']}; "
          f"RSS {rss0:.0f} -> max {out['rss_max_mb']:.0f} MB, bound {bound:.0f} MB (+{HOSTILE_BOUND_MB:.0f}): "
          f"{'held' if out['rss_max_mb'] <= bound else 'NOT HELD'}", flush=True)
    return out


def wait_until(cond, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.1)
    return cond()


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--minutes", type=float, default=10.0, help="phase 1 length")
    ap.add_argument("--tabs", type=int, default=3)
    ap.add_argument("--many-seconds", type=float, default=60.0, help="phase 2 length")
    ap.add_argument("--many-tabs", type=int, default=10)
    ap.add_argument("--rest-seconds", type=float, default=20.0)
    ap.add_argument("--hostile-seconds", type=float, default=60.0, help="phase 3 length")
    ap.add_argument("--only-hostile", action="store_true", help="only the hostile phase (with --tabs tabs)")
    a = ap.parse_args()
    server, dash = start(host="127.0.0.1", port=0)
    url = f"http://127.0.0.1:{server.get_port()}/"
    print(f"server up, RSS {rss_mb():.1f} MB", flush=True)
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            tabs = [Tab(browser, url) for _ in range(a.tabs)]
            if a.only_hostile:
                hostile_phase(dash, server, tabs, a.hostile_seconds)
                for t in tabs:
                    t.close()
                browser.close()
                return 0
            phase("soak", dash, server, tabs, 60.0 * a.minutes)
            tabs += [Tab(browser, url) for _ in range(a.many_tabs - a.tabs)]
            phase("many", dash, server, tabs, a.many_seconds)
            hostile_phase(dash, server, tabs, a.hostile_seconds)

            # a browser process that dies: its client must go away, the server must not notice otherwise
            n_before = len(server.get_clients())
            victim = subprocess.Popen([CHROMIUM, *ARGS, "--remote-debugging-port=0", url],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
            joined = wait_until(lambda: len(server.get_clients()) > n_before, 180)
            os.killpg(victim.pid, signal.SIGKILL)
            victim.wait()
            t_kill = time.monotonic()
            released = wait_until(lambda: len(server.get_clients()) == n_before, 180)
            print(f"killed browser: joined={joined} released={released} in {time.monotonic() - t_kill:.1f} s; "
                  f"clients {len(server.get_clients())} (expected {n_before}); RSS {rss_mb():.1f} MB; "
                  f"rtf {dash.sim.stats()['real_time_factor']:.3f}", flush=True)
            for t in tabs:
                t.close()
            browser.close()
        wait_until(lambda: len(server.get_clients()) == 0, 60)
        time.sleep(a.rest_seconds)
        print(f"after every tab closed and {a.rest_seconds:g} s alone: clients {len(server.get_clients())}, "
              f"RSS {rss_mb():.1f} MB, rtf {dash.sim.stats()['real_time_factor']:.3f}", flush=True)
    finally:
        shutdown(server, dash)
    return 0


if __name__ == "__main__":
    sys.exit(main())
