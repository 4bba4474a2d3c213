"""Dashboard benchmark (not a test): one headless Chromium connected for ≥ 20 s.

Prints: achieved real-time factor of the sim thread, publish rate, CPU share of the server
process, typed-value-to-plot latency (the server takes a typed number -> the page's chart
shows the new data; the number is taken after the 1 s typing pause of app/validation.py), and the
time from ``python run_dashboard.py`` to a usable page with a cold and a warm numba cache
(split into: process start -> server listening, -> page loaded, -> simulation shown running).
Diagnostics: what the server sends per published frame (messages by type, bytes), and how
busy the page's main thread is (animation frames/s, JavaScript timer rate, share of time in
long tasks) -- with the 3D view shown and with it hidden, to tell WebGL cost from plot cost.
Targets (issue 4): 1× at 20 kHz, ≥ 25 publishes/s, CPU < 30 % of one core, latency < 150 ms,
usable page < 5 s warm. Issue 11: the title and "starting the simulator…" ≤ 1 s after the URL
is printed, usable ≤ 3 s warm, machine switch ≤ 2 s warm, presentation mode CPU < 30 %.
Issue 21: **drag → plot** — the k_p slider dragged with the mouse back and forth for 10 s
(``--drag-seconds``): from a slider value reaching the server (its request queued by the slider's
callback) to the page receiving the first frame computed with it (the page's websocket worker
posting that frame's messages to the page), median ≤ 100 ms, the sim thread ≥ 0.98× real time
meanwhile; and the **band refresh**: from a typed gain change to every slider's stable range
(app/stability_panel.py TrackBands) belonging to the new values, ≤ 1 s.

    python benchmarks/bench_dashboard.py [--seconds 20] [--drag-seconds 10] [--only-drag]
    python benchmarks/bench_dashboard.py --first-touch [--runs 3]

``--only-drag`` measures only the issue-21 figures (no start-up, switch or presentation runs).
``--first-touch`` measures only issue 22's point 11 (a first start with an empty numba cache,
then ``--runs`` − 1 warm ones): from spawning ``python run_dashboard.py`` to the port accepting a
connection, to the first HTTP answer (``GET /`` sent the moment it accepts), to the title painted
(the splash, first contentful paint) and drawn by viser's own panel, and to "running" in the page;
then, on a server in this process, typed value → figure (from the value filled into the input,
i.e. its last key, to the chart showing it), the first 25 × 25 gain map (compute map pressed →
picture shown; of it, starting the map worker processes) and the first switch to the whole rotor.

The server runs in this process (its CPU share is this process's, minus nothing: the
Playwright driver and Chromium are separate processes).

Every numba cache this run uses is its own (a temporary NUMBA_CACHE_DIR, set before numba is
imported; app/meshes.py keeps its mesh cache there too): "cold" is a first start with it
empty, "warm" a second start. The machine switch is measured warm too: the table's kernels
are compiled and its meshes built into that cache by a separate process first (a switch that
compiles them takes ~4 s more; that is a first run after an install or a kernel change, not
a warm start). The first switch to the table builds its view and its simulator (only the
shown machine's are built at start); a later one only shows them.

"time to title" is the page's first paint (the browser's first-contentful-paint entry, which
is the splash of app/startup.py: the title and "starting the simulator…"), from the moment the
URL line is printed. Playwright's own polling sees it later when viser's script keeps the
page's main thread busy, so it is not used for this figure.
"""

from __future__ import annotations

import argparse
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
#: this run's own numba cache (see the docstring); numba reads it when first imported, below
CACHE_DIR = tempfile.mkdtemp(prefix="bench_dashboard_numba_")
os.environ["NUMBA_CACHE_DIR"] = CACHE_DIR

from playwright.sync_api import sync_playwright  # noqa: E402
from maglev_core.bearing.params import SPACE as _BEARING  # noqa: E402
from app.validation import TYPING_PAUSE_S  # noqa: E402

UNBALANCE_LABEL = _BEARING["unbalance_um"].label

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--disable-sync", "--no-first-run"]

PP_JS = """
([title, series]) => {
  const chart = [...document.querySelectorAll('.uplot')].find(c => c.querySelector('.u-title')?.textContent === title);
  if (!chart) return null;
  const over = chart.querySelector('.u-over');
  const row = [...chart.querySelectorAll('.u-series')].find(r => r.querySelector('.u-label')?.textContent === series);
  const b = over.getBoundingClientRect();
  let lo = Infinity, hi = -Infinity;
  for (let k = 0; k < 40; k++) {
    over.dispatchEvent(new MouseEvent('mousemove', {clientX: b.left + 2 + (b.width - 4) * (0.75 + 0.25 * k / 39),
                                                    clientY: b.top + b.height / 2, bubbles: true}));
    const v = parseFloat(row.querySelector('.u-value').textContent);
    if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  }
  return hi - lo;
}
"""


# page-side instruments, installed before the page's own scripts
INIT_JS = """
window.__lt = 0;
try { new PerformanceObserver(l => { for (const e of l.getEntries()) window.__lt += e.duration; })
        .observe({entryTypes: ['longtask']}); } catch (e) {}
window.__frames3d = 0;   // 3D frames drawn: three.js clears the colour buffer once per frame
for (const C of [WebGL2RenderingContext, WebGLRenderingContext]) {
  const clear = C.prototype.clear;
  C.prototype.clear = function (mask) { if (mask & 0x4000) window.__frames3d++; return clear.call(this, mask); };
}
"""
BUSY_JS = """
async (secs) => {
  const lt0 = window.__lt, f3d0 = window.__frames3d; let frames = 0, run = true, ticks = 0;
  const f = () => { frames++; if (run) requestAnimationFrame(f); }; requestAnimationFrame(f);
  const iv = setInterval(() => ticks++, 20);
  const t0 = performance.now();
  await new Promise(r => setTimeout(r, secs * 1000));
  run = false; clearInterval(iv);
  const dt = (performance.now() - t0) / 1000;
  return {raf: frames / dt, timers: ticks / dt, longtask: (window.__lt - lt0) / 1000 / dt,
          frames3d: (window.__frames3d - f3d0) / dt};
}
"""
#: page side: when the page receives messages from viser's websocket worker (epoch ms)
ARRIVALS_JS = """
window.__arrivals = [];
const _Worker = window.Worker;
window.Worker = function (...args) {
  const w = new _Worker(...args);
  w.addEventListener('message', () => window.__arrivals.push(performance.timeOrigin + performance.now()));
  return w;
};
window.Worker.prototype = _Worker.prototype;
"""
HIDE_3D_JS = "document.querySelectorAll('canvas').forEach(c => { if (!c.closest('.uplot')) c.style.display = 'none'; })"
SHOW_3D_JS = "document.querySelectorAll('canvas').forEach(c => { if (!c.closest('.uplot')) c.style.display = ''; })"


class MessageCounter:
    """Counts what the server queues (viser's message buffer), by message type, with sizes."""

    def __init__(self):
        import collections

        import msgspec
        import viser.infra._async_message_buffer as amb
        self.n, self.bytes = collections.Counter(), collections.Counter()
        orig = amb.AsyncMessageBuffer.push
        counter = self

        def push(buf, m):
            name = type(m).__name__
            counter.n[name] += 1
            try:
                bufs: list = []
                d = m.as_serializable_dict(bufs)
                counter.bytes[name] += len(msgspec.msgpack.encode(d)) + sum(b.nbytes for b in bufs)
            except Exception:  # noqa: BLE001 - a diagnostic only
                pass
            return orig(buf, m)

        amb.AsyncMessageBuffer.push = push

    def reset(self):
        self.n.clear()
        self.bytes.clear()



def stop_process(proc) -> None:
    """Ctrl-C a spawned dashboard, then kill it if it has not ended within 10 s."""
    proc.send_signal(2)
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait(10)

def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def number_input(pg, label: str):
    return pg.get_by_text(label, exact=True).first.locator(
        "xpath=ancestor::div[contains(@class,'mantine-Flex-root')][1]"
        "//input[contains(@class,'TextInput-input') or contains(@class,'NumberInput-input')]")   # floats are text inputs


#: (epoch seconds of the page's first contentful paint, of the splash leaving for viser's own
#: panel or None, whether the splash was on the page at that first paint)
PAINT_JS = """() => {
  const fcp = performance.getEntriesByType('paint').find(e => e.name === 'first-contentful-paint');
  return [fcp ? (performance.timeOrigin + fcp.startTime) / 1000 : null,
          window.__maglevSplashGone ? (performance.timeOrigin + window.__maglevSplashGone) / 1000 : null];
}"""


#: records when the page first shows a running simulation (a mutation observer, installed before
#: the page's scripts): Playwright's polling sees it only when the page's main thread is free,
#: up to a software-WebGL frame (~0.1-0.3 s) later than it was on screen
USABLE_JS = """
window.__usableAt = null;
new MutationObserver((_, obs) => {
  if (window.__usableAt === null && document.body && document.body.textContent.includes('· running ·')) {
    window.__usableAt = performance.now(); obs.disconnect();
  }
}).observe(document, {subtree: true, childList: true, characterData: true});
"""


def chromium_cpu_s() -> dict[str, float]:
    """CPU seconds so far of this process's Chromium processes, by type (gpu, renderer, other).
    With software WebGL (SwiftShader) the GPU process is where a 3D frame is drawn, while the
    page's main thread waits."""
    kids: dict[int, list[int]] = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as fh:
                    kids.setdefault(int(fh.read().rsplit(")", 1)[1].split()[1]), []).append(int(d))
            except OSError:
                pass
    out: dict[str, float] = {}
    todo = [os.getpid()]
    while todo:
        for c in kids.get(todo.pop(), []):
            todo.append(c)
            try:
                with open(f"/proc/{c}/cmdline", "rb") as fh:
                    cmd = fh.read()
            except OSError:
                continue
            if b"chromium" not in cmd:
                continue
            kind = "gpu" if b"--type=gpu-process" in cmd else "renderer" if b"--type=renderer" in cmd else "other"
            out[kind] = out.get(kind, 0.0) + process_cpu_s(c)
    return out


def process_cpu_s(pid: int) -> float:
    """User + system CPU seconds a process has used so far (Linux /proc)."""
    try:
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
    except OSError:
        return float("nan")
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


#: the server's CPU seconds from its start to "simulator ready", one entry per startup_time run
ready_cpu: list[float] = []
#: start -> running simulation as Playwright's polling saw it, one entry per startup_time run
polled: list[float] = []


def startup_time(browser) -> tuple[float, float, float, float, float]:
    """Seconds from spawning ``python run_dashboard.py`` to (the URL printed, the title and
    "starting the simulator…" painted -- measured from the URL line --, the page loaded, the
    page showing a running simulation, viser's own panel with the title drawn -- from the URL
    line)."""
    port = free_port()
    t0, epoch0 = time.perf_counter(), time.time()
    proc = subprocess.Popen([sys.executable, "run_dashboard.py", "--port", str(port)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    t_listen: list[float] = []
    epoch_listen: list[float] = []

    def watch():   # the server prints its URL line once its page shows the title
        for line in proc.stdout:
            if b"Maglev Lab dashboard:" in line and not t_listen:
                epoch_listen.append(time.time())
                t_listen.append(time.perf_counter() - t0)
            if b"simulator ready" in line:   # the server's own CPU time until then (load-independent)
                ready_cpu.append(process_cpu_s(proc.pid))

    import threading
    threading.Thread(target=watch, daemon=True).start()
    try:
        pg = browser.new_page(viewport={"width": 1280, "height": 720})
        pg.add_init_script(USABLE_JS)
        while not t_listen:            # a user opens the address once it is printed
            if time.perf_counter() - t0 > 120 or proc.poll() is not None:
                raise RuntimeError("the dashboard did not print its address")
            time.sleep(0.01)
        pg.goto(f"http://127.0.0.1:{port}/", timeout=60000)
        t_loaded = time.perf_counter() - t0
        pg.get_by_text("Maglev Lab").first.wait_for(timeout=300000)
        pg.get_by_text("starting the simulator…").first.wait_for(timeout=300000)
        pg.get_by_text("· running ·").first.wait_for(timeout=300000)   # a cold numba cache on a loaded machine
        dt_polled = time.perf_counter() - t0
        usable_at = pg.evaluate("performance.timeOrigin + window.__usableAt") / 1000
        dt = usable_at - epoch0 if usable_at else dt_polled
        polled.append(dt_polled)
        fcp, gone = pg.evaluate(PAINT_JS)
        pg.close()
        if fcp is None or (gone is not None and gone < fcp):
            raise RuntimeError("the page's first paint was not the start-up splash")
        return (t_listen[0], fcp - epoch_listen[0], t_loaded, dt,
                float("nan") if gone is None else gone - epoch_listen[0])
    finally:
        stop_process(proc)


#: records when a text first appears in the page (a mutation observer: "building…" may be on
#: screen for only as long as the build takes, shorter than a polling round trip)
FIRST_SEEN_JS = """
(needle) => {
  window.__firstSeen = null;
  const t0 = performance.now();
  const obs = new MutationObserver(() => {
    if (window.__firstSeen === null && document.body.textContent.includes(needle)) {
      window.__firstSeen = (performance.now() - t0) / 1000; obs.disconnect();
    }
  });
  obs.observe(document.body, {subtree: true, childList: true, characterData: true});
}
"""


def machine_switch(pg, dash, target: str) -> tuple[float, float]:
    """Seconds from choosing ``target`` to the page showing "building …" (nan when the machine
    was built before) and to it showing the target machine running (its simulator built on
    first use)."""
    import re

    pg.evaluate(FIRST_SEEN_JS, f"building the {target} simulator")
    t0 = time.perf_counter()
    dash.sim.command("system", target)          # as the machine dropdown does
    running = pg.get_by_text(re.compile(rf"^{target} · t = .* · running"))
    while time.perf_counter() - t0 < 60:
        if running.count():
            t_running = time.perf_counter() - t0
            seen = pg.evaluate("window.__firstSeen")
            return (float("nan") if seen is None else seen), t_running
        time.sleep(0.01)
    return float("nan"), float("nan")


def typed_to_plot(pg, dash, n: int = 5) -> tuple[list[float], list[float]]:
    """Type a large unbalance ``n`` times; seconds from the server taking each value to the
    page's chart showing it, and from typing it to the server taking it (the typing pause)."""
    # typed value -> plot: type a large unbalance in the page, wait until the page's chart
    # shows it. A typed number is taken by the server once the typing has paused for
    # app.validation.TYPING_PAUSE_S (issue 10: half-typed numbers are never applied), so the
    # latency is timed from that moment: the GUI callback queueing the request (stamped
    # here, same clock). Timed from the tab change instead, it measured that pause minus
    # however long Playwright's click took in a busy page (0.4-3 s): 244-368 ms "latencies".
    taken: list[float] = []
    set_param = dash.requests.set_param

    def stamped(system, name, value):
        if name == "unbalance_um":
            taken.append(time.monotonic())
        return set_param(system, name, value)

    dash.requests.set_param = stamped
    latencies, pauses = [], []
    for k in range(n):
        value = 2.0
        pg.get_by_role("tab", name="controls").click()
        box = number_input(pg, UNBALANCE_LABEL)
        box.fill(str(value))
        pg.get_by_role("tab", name="plots").click()
        time.sleep(TYPING_PAUSE_S + 0.3)
        base = pg.evaluate(PP_JS, ["Displacement [µm]", "x [µm]"])
        pg.get_by_role("tab", name="controls").click()
        box = number_input(pg, UNBALANCE_LABEL)
        n0 = len(taken)
        box.fill(str(90.0 - k))
        t_typed = time.monotonic()
        pg.get_by_role("tab", name="plots").click()
        while time.monotonic() - t_typed < TYPING_PAUSE_S + 10:
            pp = pg.evaluate(PP_JS, ["Displacement [µm]", "x [µm]"])
            if pp is not None and base is not None and pp > 3 * max(base, 1.0) and len(taken) > n0:
                latencies.append(time.monotonic() - taken[-1])
                pauses.append(taken[-1] - t_typed)
                break
    dash.requests.set_param = set_param
    return latencies, pauses


def drag_to_plot(pg, dash, seconds: float = 10.0, name: str = "kp", amplitude_px: float = 10.0,
                 period_s: float = 2.0) -> dict:
    """Hold the mouse on ``name``'s slider thumb and move it back and forth (±``amplitude_px``, a
    ``period_s`` sine) for ``seconds``. Per published frame that carries a new slider value: the
    time from that value's request (queued by the slider's callback) to the page receiving the
    frame; the sim thread's real-time factor over the drag; how many values reached the server
    and how many of them the sim thread coalesced away."""
    import bisect
    import math

    sim, run = dash.sim, dash.runs["bearing"]
    track = dash.views["bearing"].controls.tracks[name]
    frames: list[tuple[float, float]] = []          # (request -> frame sent [s], frame sent [epoch s])
    publish = sim._publish

    def timed_publish():
        stamp = sim._set_stamp
        publish()
        if stamp is not None:
            frames.append((time.monotonic() - stamp, time.time()))

    sim._publish = timed_publish
    pg.get_by_role("tab", name="controls").click()
    root = pg.locator(f'[id="{track.slider._impl.uuid}"]')
    root.scroll_into_view_if_needed()
    box = root.locator(".mantine-Slider-thumb").bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    changes0, coalesced0 = sim.param_changes, sim.coalesced
    pg.mouse.move(x, y)
    pg.mouse.down()
    t_sim0, w0 = run.sim.t_s, time.perf_counter()
    pg.evaluate("window.__arrivals = []")
    moves = 0
    while (t := time.perf_counter() - w0) < seconds:
        pg.mouse.move(x + amplitude_px * math.sin(2 * math.pi * t / period_s), y)
        moves += 1
    t_sim1, w1 = run.sim.t_s, time.perf_counter()
    pg.mouse.up()
    time.sleep(0.5)
    sim._publish = publish
    arrivals = sorted(a / 1000 for a in pg.evaluate("window.__arrivals"))
    lat = []
    for server_s, sent in frames:
        k = bisect.bisect_left(arrivals, sent)
        if k < len(arrivals):
            lat.append(server_s + arrivals[k] - sent)
    return {"latencies": lat, "server": [f for f, _ in frames], "rtf": (t_sim1 - t_sim0) / (w1 - w0),
            "moves": moves, "changes": sim.param_changes - changes0, "coalesced": sim.coalesced - coalesced0,
            "seconds": w1 - w0}


def band_refresh(dash, n: int = 5, name: str = "kp") -> list[float]:
    """Seconds from a typed change of ``name`` (a new value each time) to every tracked slider's
    stable range on the page belonging to the new values (TrackBands: no "updating…")."""
    view = dash.views["bearing"]
    bands = view.track_bands
    out = []
    for k in range(n):
        value = round(0.40 + 0.011 * (k + 1), 4)
        t0 = time.monotonic()
        view.controls.handles[name].value = str(value)       # as a typed value reaches the callback
        while time.monotonic() - t0 < 60:
            values = dash.runs["bearing"].values
            if values[name] == value:
                results, _ = dash.analysis.snapshot("bearing")
                if all(bands.bands(results, b, values)[1] for b in bands.items):
                    out.append(time.monotonic() - t0)
                    break
            time.sleep(0.005)
    view.controls.handles[name].value = "0.4"
    return out


def med(xs):
    return sorted(xs)[len(xs) // 2] if xs else float("nan")


def print_drag(drag: dict, refresh: list[float]) -> None:
    lat = drag["latencies"]
    print(f"drag -> plot (k_p slider, mouse held {drag['seconds']:.1f} s, {drag['moves']} mouse moves): median "
          f"{1000 * med(lat):.0f} ms, max {1000 * max(lat, default=float('nan')):.0f} ms over {len(lat)} frames "
          f"with a new value (target median ≤ 100 ms); of which server (request -> frame sent) median "
          f"{1000 * med(drag['server']):.1f} ms; {drag['changes']} values applied, {drag['coalesced']} coalesced "
          f"away; sim thread {drag['rtf']:.3f}× real time during the drag (target ≥ 0.98×)")
    print(f"band refresh (typed k_p change -> every slider's stable range for the new values): median "
          f"{1000 * med(refresh):.0f} ms, max {1000 * max(refresh, default=float('nan')):.0f} ms over "
          f"{len(refresh)} changes (target ≤ 1 s)")


def only_drag(args) -> int:
    from app.server import shutdown, start

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        server, dash = start(port=free_port())
        pg = browser.new_page(viewport={"width": 1400, "height": 1000})
        pg.add_init_script(ARRIVALS_JS)
        pg.goto(f"http://127.0.0.1:{server.get_port()}/")
        pg.get_by_text("· running ·").first.wait_for(timeout=300000)
        dash.analysis.wait_idle("bearing", 300)
        time.sleep(1.0)
        drag = drag_to_plot(pg, dash, args.drag_seconds)
        dash.analysis.wait_idle("bearing", 300)
        refresh = band_refresh(dash)
        shutdown(server, dash)
        browser.close()
    print_drag(drag, refresh)
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} (other work shares the cores)")
    shutil.rmtree(CACHE_DIR, ignore_errors=True)
    return 0


def first_start(browser) -> dict:
    """One start of ``python run_dashboard.py``: seconds from the spawn to the port accepting, the
    first HTTP answer (a GET / sent the moment it accepts, read to its end), the splash painted,
    viser's own panel with the title, and "running" shown (the page opened when the port accepts)."""
    import http.client
    import threading

    port = free_port()
    epoch0, t0 = time.time(), time.perf_counter()
    proc = subprocess.Popen([sys.executable, "run_dashboard.py", "--port", str(port)], cwd=ROOT,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    out: dict = {}
    try:
        while True:
            with socket.socket() as c:
                c.settimeout(0.5)
                if c.connect_ex(("127.0.0.1", port)) == 0:
                    break
            if time.perf_counter() - t0 > 120 or proc.poll() is not None:
                raise RuntimeError("the dashboard never accepted a connection")
            time.sleep(0.002)
        out["accept"] = time.perf_counter() - t0

        def get():
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
            conn.request("GET", "/")
            conn.getresponse().read()
            out["http"] = time.perf_counter() - t0
            conn.close()

        getter = threading.Thread(target=get)
        getter.start()
        pg = browser.new_page(viewport={"width": 1280, "height": 720})
        pg.add_init_script(USABLE_JS)
        cpu0 = chromium_cpu_s()
        pg.goto(f"http://127.0.0.1:{port}/", timeout=120000)
        pg.get_by_text("· running ·").first.wait_for(timeout=300000)
        cpu1 = chromium_cpu_s()
        out["page_cpu"] = sum(cpu1.values()) - sum(cpu0.values())   # Chromium's CPU: not the load's
        out["page_cpu_by"] = {k: cpu1.get(k, 0.0) - cpu0.get(k, 0.0) for k in cpu1}
        out["server_cpu"] = process_cpu_s(proc.pid)
        usable_at = pg.evaluate("performance.timeOrigin + window.__usableAt") / 1000
        fcp, gone = pg.evaluate(PAINT_JS)
        getter.join(120)
        out["splash"] = fcp - epoch0 if fcp else float("nan")
        out["title"] = gone - epoch0 if gone else float("nan")
        out["running"] = usable_at - epoch0
        pg.close()
        return out
    finally:
        stop_process(proc)


def first_map(pg, dash) -> tuple[float, float, float]:
    """The parameter map tab's **compute map** pressed in the page: seconds to the picture on
    the page, the worker's own request → result, and of it the wait for its processes to start
    (0 when they were running already: started in the background, app/map_panel.py)."""
    panel = dash.map
    serial0 = panel.worker.serial
    pg.get_by_role("tab", name="parameter map").click()
    t0 = time.perf_counter()
    pg.get_by_role("button", name="compute map").click()
    while panel.worker.serial == serial0:
        if time.perf_counter() - t0 > 300:
            return float("nan"), float("nan"), float("nan")
        time.sleep(0.01)
    pg.locator("img").last.wait_for(timeout=60000)
    while pg.get_by_text("no map yet", exact=False).count():
        time.sleep(0.01)
    shown = time.perf_counter() - t0
    waited = getattr(panel.worker, "map_waited_start_s", panel.worker.started_s)   # (a tree before the prestart)
    return shown, panel.worker.seconds, float("nan") if waited is None else waited


def first_touch(args) -> int:
    from app.server import shutdown, start

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        starts = [first_start(browser) for _ in range(args.runs)]
        # the whole rotor's kernel compiled into this run's cache by another process: a warm switch
        subprocess.run([sys.executable, "-c", "from maglev_core.systems import get_system; "
                        "from maglev_core.presets import load_preset; "
                        "v = dict(load_preset('xu2017-rotor').values); get_system('rotor').Simulator(v).advance(10)"],
                       cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        try:
            from app.server import MAP_PRESTART_S
            server, dash = start(port=free_port(), map_prestart_s=MAP_PRESTART_S)   # as maglev dashboard
        except ImportError:     # a tree from before the map processes' prestart (a before / after run)
            server, dash = start(port=free_port())
        pg = browser.new_page(viewport={"width": 1280, "height": 720})
        pg.goto(f"http://127.0.0.1:{server.get_port()}/")
        pg.get_by_text("· running ·").first.wait_for(timeout=300000)
        time.sleep(1.0)
        latencies, pauses = typed_to_plot(pg, dash, n=5)
        pg.get_by_role("tab", name="plots").click()
        gain_map = first_map(pg, dash)
        pg.get_by_role("tab", name="plots").click()
        rotor = machine_switch(pg, dash, "rotor")
        shutdown(server, dash)
        browser.close()
    for k, s in enumerate(starts):
        print(f"start {k + 1} ({'cold' if k == 0 else 'warm'} numba cache): port accepting {s['accept']:.2f} s, "
              f"first HTTP answer {s['http']:.2f} s, title painted (splash) {s['splash']:.2f} s, viser's panel "
              f"with the title {s['title']:.2f} s, 'running' shown {s['running']:.2f} s; CPU until then: Chromium "
              f"{s['page_cpu']:.2f} s (" + ", ".join(f"{k} {v:.2f}" for k, v in sorted(s['page_cpu_by'].items()))
              + f"), the server {s['server_cpu']:.2f} s")
    total = [a + b for a, b in zip(pauses, latencies)]
    print(f"typed value -> figure, from the last key: median {1000 * med(total):.0f} ms, "
          f"{1000 * min(total, default=float('nan')):.0f}–{1000 * max(total, default=float('nan')):.0f} ms over "
          f"{len(total)} values; of which waiting for the typing pause {1000 * med(pauses):.0f} ms (median)")
    print(f"first 25 × 25 gain map: compute map pressed -> picture shown {gain_map[0]:.2f} s (worker: request -> "
          f"result {gain_map[1]:.2f} s, of which waiting for its processes to start {gain_map[2]:.2f} s)")
    print(f"first switch to the whole rotor: 'building…' shown {rotor[0]:.2f} s, rotor running shown {rotor[1]:.2f} s")
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} (other work shares the cores)")
    shutil.rmtree(CACHE_DIR, ignore_errors=True)
    return 0


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--drag-seconds", type=float, default=10.0)
    ap.add_argument("--only-drag", action="store_true")
    ap.add_argument("--first-touch", action="store_true")
    ap.add_argument("--runs", type=int, default=3)
    args = ap.parse_args()
    if args.only_drag:
        return only_drag(args)
    if args.first_touch:
        return first_touch(args)
    counter = MessageCounter()
    from app.server import shutdown, start

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        cold = startup_time(browser)     # CACHE_DIR empty
        warm = startup_time(browser)
        # the table's kernels compiled and its meshes built into this run's caches by another
        # process: a warm switch
        subprocess.run([sys.executable, "-c", "from maglev_core.systems import get_system; "
                        "from maglev_core.presets import load_preset; import viser; "
                        "from app.scene_table import TableScene; "
                        "v = dict(load_preset('hu2009').values); get_system('table').Simulator(v).advance(10); "
                        "s = viser.ViserServer(host='127.0.0.1', port=0, verbose=False); TableScene(s, v); s.stop()"],
                       cwd=ROOT, check=True, stdout=subprocess.DEVNULL)

        server, dash = start(port=free_port())
        pg = browser.new_page(viewport={"width": 1400, "height": 1000})
        pg.add_init_script(INIT_JS)
        pg.add_init_script(ARRIVALS_JS)
        pg.goto(f"http://127.0.0.1:{server.get_port()}/")
        pg.get_by_text("· running ·").first.wait_for(timeout=30000)
        pg.get_by_role("tab", name="plots").click()
        time.sleep(1.0)
        sim = dash.sim
        run = dash.runs["bearing"]
        counter.reset()
        t_sim0, f0, c0, w0 = run.sim.t_s, sim.frames, time.process_time(), time.perf_counter()
        g0 = chromium_cpu_s().get("gpu", 0.0)
        busy = pg.evaluate(BUSY_JS, min(args.seconds, 8.0))   # the page, while the server runs
        busy["gpu_ms"] = 1000 * (chromium_cpu_s().get("gpu", 0.0) - g0) / max(1.0, busy["frames3d"] * min(args.seconds, 8.0))
        time.sleep(max(0.0, args.seconds - (time.perf_counter() - w0)))
        t_sim1, f1, c1, w1 = run.sim.t_s, sim.frames, time.process_time(), time.perf_counter()
        per_frame = {k: (counter.n[k] / (f1 - f0), counter.bytes[k] / (f1 - f0)) for k in counter.n}
        pg.evaluate(HIDE_3D_JS)
        time.sleep(0.5)
        busy_hidden = pg.evaluate(BUSY_JS, 4.0)
        pg.evaluate(SHOW_3D_JS)
        time.sleep(0.5)
        wall = w1 - w0
        rtf = (t_sim1 - t_sim0) / wall
        pubs = (f1 - f0) / wall
        cpu = (c1 - c0) / wall

        latencies, pauses = typed_to_plot(pg, dash)
        server_lat = sorted(sim.set_latencies)
        dash.analysis.wait_idle("bearing", 300)
        drag = drag_to_plot(pg, dash, args.drag_seconds)
        dash.analysis.wait_idle("bearing", 300)
        refresh = band_refresh(dash)
        pg.get_by_role("tab", name="plots").click()

        # machine switch (first use of the table: its simulator is built then), and back
        switch = machine_switch(pg, dash, "table")
        back = machine_switch(pg, dash, "bearing")
        again = machine_switch(pg, dash, "table")      # both machines built now
        machine_switch(pg, dash, "bearing")
        # presentation mode: the server's CPU share with the large charts
        pg.set_viewport_size({"width": 1280, "height": 720})
        dash.sim.command("present", True)
        time.sleep(2.0)
        c0, w0 = time.process_time(), time.perf_counter()
        time.sleep(max(5.0, args.seconds / 2))
        cpu_present = (time.process_time() - c0) / (time.perf_counter() - w0)
        shutdown(server, dash)
        browser.close()

    print(f"sim thread real-time factor : {rtf:.3f}×  at {1 / run.sim.dt_s / 1000:g} kHz  (target 1×)")
    print(f"publish rate                : {pubs:.1f} /s  (target ≥ 25)")
    print(f"server process CPU          : {100 * cpu:.1f} % of one core  (target < 30 %)")
    print(f"typed value -> plot, in the page: median {1000 * med(latencies):.0f} ms, max "
          f"{1000 * max(latencies, default=float('nan')):.0f} ms over {len(latencies)} changes (target < 150 ms), "
          f"timed from the server taking the value, {1000 * med(pauses):.0f} ms (median) after it was typed "
          f"(the typing pause, {1000 * TYPING_PAUSE_S:.0f} ms)")
    print(f"  of which server (request -> frame sent): median {1000 * med(server_lat):.1f} ms")
    print_drag(drag, refresh)
    print(f"time to title (URL printed -> title and 'starting the simulator…' painted): "
          f"cold {cold[1]:.2f} s, warm {warm[1]:.2f} s  (target ≤ 1 s); viser's own panel with the title: "
          f"cold {cold[4]:.2f} s, warm {warm[4]:.2f} s")
    print(f"startup to usable page      : cold numba cache {cold[3]:.1f} s, warm {warm[3]:.1f} s  (target ≤ 3 s warm)")
    for k, (name, (a, t, b, c, _)) in enumerate((("cold", cold), ("warm", warm))):
        cpu_ready = ready_cpu[k] if k < len(ready_cpu) else float("nan")
        print(f"  {name}: URL printed {a:.1f} s, page loaded {b:.1f} s, running simulation shown {c:.1f} s "
              f"(seen by Playwright's polling {polled[k]:.1f} s); the server used {cpu_ready:.2f} s of CPU "
              f"until its simulator ran")
    print(f"machine switch bearing -> table (first use, builds its view and simulator; kernels and meshes cached): "
          f"'building…' shown {switch[0]:.2f} s, table running shown {switch[1]:.2f} s  (target ≤ 2 s warm); "
          f"back to the bearing {back[1]:.2f} s; to the table again (built) {again[1]:.2f} s")
    print(f"server process CPU, presentation mode (1280×720, bearing): {100 * cpu_present:.1f} % of one core "
          f"(target < 30 %)")
    print("per published frame, the server sends:")
    for k, (n, b) in sorted(per_frame.items(), key=lambda kv: -kv[1][1]):
        print(f"  {k:28s} {n:5.2f} messages  {b / 1000:7.2f} kB")
    print(f"  total                        {sum(n for n, _ in per_frame.values()):5.2f} messages  "
          f"{sum(b for _, b in per_frame.values()) / 1000:7.2f} kB")
    for name, b in (("3D view shown ", busy), ("3D view hidden", busy_hidden)):
        print(f"page main thread, {name}: {b['raf']:.1f} animation frames/s, {b['timers']:.1f} timers/s "
              f"(of 50), {100 * b['longtask']:.0f} % of the time in long tasks")
    print(f"3D frames drawn: {busy['frames3d']:.1f} /s, {busy['gpu_ms']:.0f} ms of GPU-process CPU each "
          f"(software WebGL: SwiftShader draws them on the CPU)")
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} (other work shares the cores)")
    shutil.rmtree(CACHE_DIR, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
