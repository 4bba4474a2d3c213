"""The "parameter map" tab of the plots panel: a 25 × 25 map of two parameters around the current values.

Pick two parameters (x, y), a span and the metric; **compute map** runs the 625 scenario
runs in worker processes (:class:`MapWorker`: the sweep engine's local pool, two spawned
processes, so neither the sim thread nor the dashboard process does the work), supervised
like the analysis children (a dead, stopped or hung worker is replaced and the map rerun). Each point is
``maglev simulate`` exactly (:mod:`maglev_core.sweep.live_map`): its colour is the simulated
metric where the point is stable, red where the linear analysis says unstable, black where
the simulation touched down, orange where it grew or clipped otherwise (those not in the colour
scale, whose range is robust: :meth:`~maglev_core.sweep.live_map.MapResult.colour_range`). The
current point (a ring) moves as the sliders move; the best point (lower than the current
values' by more than the metric's noise, stable both ways: ``MapResult.best``) has a white
frame. The grid's values are rounded to the parameters' resolution, so the inputs show 604,
not 604.1666666666666. **go to the best point** / **go to point (i, j)** set the values through the
parameter inputs themselves (assigning an input's value runs the callback a user's input
runs: the same validation and the same request to the simulation).

Callbacks only set flags; :meth:`MapPanel.update` (the sim thread, at its publish) starts
computations, draws and writes every handle. The picture (axes, ticks, colour bar) is drawn by
matplotlib in the map process (:func:`maglev_core.sweep.heatmap.live_image`), the ring on a
copy here with NumPy (no matplotlib in the dashboard process).
"""

from __future__ import annotations

import math
import signal
import threading
import time
from concurrent.futures import TimeoutError as FuturesTimeout
from concurrent.futures.process import BrokenProcessPool
from typing import Any

import numpy as np

from maglev_core.params import ParamError
from maglev_core.sweep import heatmap, live_map

from . import number_input
from .analysis_worker import WATCH_S, _cpu_s, _stopped, hung, job_cpu_s
from .numbers import fmt
from .text import clip, literal

#: the ring of the current values (px) and its colours: white inside the map, orange outside
RING_PX = 8
WHITE, ORANGE = (255, 255, 255), heatmap.GREW_RGB
#: the x / y parameters offered (numeric, live or not: the map runs each point from a reset)
DEFAULT_AXES = {"bearing": ("kg", "krc")}


def position_px(res: live_map.MapResult, where: tuple, x: float, y: float) -> tuple[float, float, bool]:
    """Pixel (column, row) of the values (x, y) in the picture whose grid is ``where``
    (:func:`maglev_core.sweep.heatmap.live_image`), and whether they are inside the map."""
    c0, c1, r0, r1 = where
    fx = (x - res.xs[0]) / (res.xs[-1] - res.xs[0]) if res.xs[-1] != res.xs[0] else 0.5
    fy = (y - res.ys[0]) / (res.ys[-1] - res.ys[0]) if res.ys[-1] != res.ys[0] else 0.5
    inside = 0.0 <= fx <= 1.0 and 0.0 <= fy <= 1.0
    fx, fy = min(max(fx, 0.0), 1.0), min(max(fy, 0.0), 1.0)
    return c0 + fx * (c1 - c0), r0 + fy * (r1 - r0), inside


def render(res: live_map.MapResult, picture: tuple, current: tuple[float, float] | None) -> np.ndarray:
    """The map's picture (axes, colour bar, classes, best frame: drawn in the map process) with
    the current values' ring painted on a copy."""
    img, where = picture
    img = img.copy()
    if current is not None:
        col, row, inside = position_px(res, where, *current)
        rr, cc = np.mgrid[0:img.shape[0], 0:img.shape[1]]
        d = np.hypot(rr + 0.5 - row, cc + 0.5 - col)
        img[(d >= RING_PX - 1.5) & (d <= RING_PX + 1.5)] = (0, 0, 0)
        img[(d >= RING_PX - 0.7) & (d <= RING_PX + 0.7)] = WHITE if inside else ORANGE
        img[d <= 1.5] = (0, 0, 0)
    return img


#: (the watchdog checks the map's worker processes every ``WATCH_S``, idle or mid-map, as the
#: analysis lanes do: app/analysis_worker.py)
#: a map whose processes fail this many times in a row (a point that crashes them) is reported
#: as failed instead of being rerun for ever
MAX_ATTEMPTS = 3
#: the CPU-time rule for a hung worker: a chunk of ``n`` points of ``samples`` samples each may
#: take ``HANG_BASE_S + n · (HANG_POINT_S + samples · HANG_SAMPLE_S)`` of CPU time. Measured, a
#: point of the default map (0.4 s at 20 kHz, 8000 samples, with its verdict) costs ~13 ms;
#: the rule allows it 180 ms (≈ 14×), so only a worker in a loop reaches it
HANG_BASE_S, HANG_POINT_S, HANG_SAMPLE_S = 30.0, 0.1, 10e-6


def hang_cpu_s(points: int, samples: float) -> float:
    """CPU seconds after which a worker computing ``points`` points of ``samples`` is hung."""
    return HANG_BASE_S + points * (HANG_POINT_S + samples * HANG_SAMPLE_S)


#: what the pool says when it has lost a worker, and how long to look for the worker's own cause
BROKEN = "the map processes stopped working"
CAUSE_WAIT_S = 2.0


class _Replace(Exception):
    """A worker process must be replaced (the message says why, for the page)."""


class MapWorker:
    """One thread and (by default) two worker processes computing maps, the rows split
    between them; the newest request wins. Two because one took 9.6 s for 625 runs at load
    ≈ 10 and two 4.2 s (benchmarks/bench_live_map.py); a map is asked for, not continuous.

    **Supervised** like the analysis children: every :data:`WATCH_S`, idle or mid-map, a
    worker that has ended (SIGKILL, a crash) or is stopped (SIGSTOP) gets the pool replaced
    by new processes, and so does one that spent :func:`hang_cpu_s` of CPU time on its rows
    (CPU time, not wall time: on a loaded machine a worker waits for a core). A map in
    progress is then computed again; :attr:`restarting` / :attr:`note` say what happened."""

    def __init__(self, workers: int = 2, hang_s=hang_cpu_s):
        self.workers = workers
        self.hang_s = hang_s
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self._pending: tuple | None = None
        self._prepare: tuple | None = None  # (system, values): start the processes before any map
        self.preparing = False              # starting them so, with no map asked for yet
        self._thread: threading.Thread | None = None
        self._backend = None
        self._started_with: tuple | None = None   # (system, values) the processes were started with
        self._job: tuple = ({}, None)       # the map being computed: pid -> (wall, CPU) at its start, CPU limit
        self.state = "idle"                 # idle | starting | computing | restarting
        self.result: live_map.MapResult | None = None
        self.picture: tuple | None = None    # the result's picture and its grid (heatmap.live_image)
        self.error: str | None = None
        self.serial = 0                     # bumps on every finished result (or error)
        self.seconds: float | None = None   # request -> result, this process's view
        self.started_s: float | None = None  # how long starting the worker process took
        self.map_waited_start_s: float | None = None  # of the newest map: its wait for a start (0: ready)
        self.restarts = 0                   # worker pools replaced by the watchdog
        self.restarting: str | None = None  # why the processes are being replaced right now
        self.note: str | None = None        # what the watchdog did for the newest map

    def request(self, *args) -> None:
        """(system, values, x_name, xs, y_name, ys, metric, (x label, y label, metric label)):
        compute this map next, and draw it (in the map process too)."""
        with self._lock:
            self._pending = (time.monotonic(), args)
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="maglev-map", daemon=True)
                self._thread.start()
        self._wake.set()

    def prepare(self, system: str, values: dict) -> None:
        """Start the worker processes in the background (this object's thread, supervised as
        ever), so the first map does not wait for them: 3.5 s of the first 25 × 25 map's 11.8 s
        (issue 22 point 11) was starting them. Nothing if they run or a map was asked for."""
        with self._lock:
            if self._backend is not None or self._prepare is not None or self._pending is not None:
                return
            self._prepare = (system, dict(values))
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name="maglev-map", daemon=True)
                self._thread.start()
        self._wake.set()

    @property
    def preparing_only(self) -> bool:
        """Starting the processes before any map was asked for (nothing to tell the page)."""
        with self._lock:
            return self.preparing and self._pending is None

    @property
    def busy(self) -> bool:
        with self._lock:
            return self._pending is not None or self.state != "idle"

    def pids(self) -> list[int]:
        """The worker processes' ids (none before the first map)."""
        backend = self._backend
        return [] if backend is None else backend.pids()

    def _run(self) -> None:
        while not self._stop.is_set():
            self._wake.wait(WATCH_S)
            self._wake.clear()
            with self._lock:
                item, self._pending = self._pending, None
                prepare, self._prepare = self._prepare, None
            if item is None and prepare is not None and self._backend is None:
                self._prepare_now(*prepare)
                continue
            if item is None:
                self._watch_idle()
                continue
            t0, args = item
            self.note = None
            try:
                res = self._compute(args)
            except Exception as exc:  # noqa: BLE001 - shown in the panel
                if self._stop.is_set():
                    return
                with self._lock:
                    self.error, self.state = f"{type(exc).__name__}: {exc}", "idle"
                    self.serial += 1
                continue
            with self._lock:
                if res is not None:
                    (self.result, self.picture), self.error, self.seconds = res, None, time.monotonic() - t0
                    self.serial += 1
                self.state = "idle"

    # -- the watchdog -----------------------------------------------------------------------
    def _health(self, started: dict[int, tuple[float, float | None]] | None = None,
                limit_s: float | None = None) -> str | None:
        """Why the worker processes cannot serve (None: they can). ``started``: pid -> (wall,
        CPU) when the current map was sent, for the CPU-time rule."""
        backend = self._backend
        if backend is None:
            return None
        procs = backend.processes()
        ended = [p for p in procs if p.exitcode is not None or not p.is_alive()]
        if ended:   # once one dies the pool terminates the others (SIGTERM): name the first cause
            first = min(ended, key=lambda p: p.exitcode == -signal.SIGTERM)
            return f"a map process ended (exit code {first.exitcode})"
        for proc in procs:
            if _stopped(proc.pid):
                return "a map process was stopped"
            if started is not None and proc.pid in started and limit_s is not None:
                t0, cpu0 = started[proc.pid]
                if hung(proc.pid, t0, cpu0, limit_s):
                    return (f"a map process spent {job_cpu_s(proc.pid, t0, cpu0):.0f} s of CPU time "
                            f"without answering (limit {limit_s:.0f} s)")
        if backend.broken():
            return BROKEN
        return None

    def _cause(self) -> str:
        """Why the pool broke, once the processes' states say it: the pool notices a dead worker
        before this thread can always read its exit code (a waitpid race with the pool's own
        thread), so look again for up to :data:`CAUSE_WAIT_S` before settling for the pool's word."""
        deadline = time.monotonic() + CAUSE_WAIT_S
        while True:
            why = self._health()
            if why not in (None, BROKEN) or time.monotonic() >= deadline:
                return why or BROKEN
            time.sleep(0.02)

    def _watch_idle(self) -> None:
        """Between maps: replace dead or stopped processes at once, so the next map finds them ready."""
        why = self._health()
        if why is None or self._started_with is None:
            return
        self._replace(why, "replaced by new processes")
        self._start_ahead(*self._started_with)
        self.restarting = None

    def _prepare_now(self, system: str, values: dict) -> None:
        self.preparing = True
        self._start_ahead(system, values)
        self.preparing = False

    def _start_ahead(self, system: str, values: dict) -> None:
        """Start the processes before a map needs them; if that fails, the next map starts them
        again and says why."""
        try:
            self._start(system, values)
        except Exception:  # noqa: BLE001 - see the docstring
            self._kill_backend()
        finally:
            self.state = "idle"

    def _replace(self, why: str, note: str) -> None:
        self.restarts += 1
        self.restarting, self.note = why, f"{why}: {note}"
        self.state = "restarting"
        self._kill_backend()

    def _kill_backend(self) -> None:
        backend, self._backend = self._backend, None
        if backend is not None:
            backend.close(cancel=True)      # SIGKILL: a stopped process ignores anything else

    # -- computing --------------------------------------------------------------------------
    def _start(self, system: str, values: dict) -> None:
        from maglev_core.sweep.backends import LocalBackend

        if self.state != "restarting":
            self.state = "starting"
        t = time.monotonic()
        backend = LocalBackend(self.workers, start_method="spawn")   # never fork a threaded server
        self._backend = backend
        self._started_with = (system, dict(values))
        try:
            backend.prepare(system, values, None)
        except BrokenProcessPool:
            raise _Replace("a map process ended while starting") from None
        self.started_s = time.monotonic() - t

    def _compute(self, args) -> tuple | None:
        """The map of ``args``, computed again on new processes whenever the watchdog replaces them."""
        for _ in range(MAX_ATTEMPTS):
            try:
                return self._compute_once(args)
            except _Replace as why:
                if self._stop.is_set():
                    return None
                self._replace(str(why), "new processes computed the map again")
        self.restarting = None
        raise RuntimeError(f"the map processes failed {MAX_ATTEMPTS} times in a row (last: {self.note})")

    def _compute_once(self, args) -> tuple | None:
        system, values, x_name, xs, y_name, ys, metric, labels = args
        self.map_waited_start_s = 0.0
        if self._backend is None:
            self._start(system, values)
            self.map_waited_start_s = self.started_s
        self.restarting = None
        self.state = "computing"
        chunks = [c for c in np.array_split(np.asarray(ys, float), self.workers) if len(c)]
        samples = _samples(values, x_name, xs, y_name, ys)
        limit = max(self.hang_s(len(xs) * len(c), samples) for c in chunks)
        self._job = ({pid: (time.monotonic(), _cpu_s(pid)) for pid in self.pids()}, limit)
        try:
            futures = [self._backend.submit(live_map.compute, system, values, x_name, xs, y_name, c, metric)
                       for c in chunks]
        except BrokenProcessPool:
            raise _Replace(self._cause()) from None
        parts = [self._wait(f) for f in futures]
        if any(p is None for p in parts):
            return None
        first = parts[0]
        cat = {k: np.concatenate([getattr(p, k) for p in parts], axis=0)
               for k in ("value", "linear_stable", "sim_stable", "touchdown")}
        res = live_map.MapResult(system, x_name, y_name, first.xs, np.asarray(ys, float), metric, **cat,
                                 base=first.base, elapsed_s=max(p.elapsed_s for p in parts), around=first.around)
        picture = self._wait(self._backend.submit(heatmap.live_image, res, *labels))   # matplotlib: not here
        return None if picture is None else (res, picture)

    def _wait(self, future) -> Any:
        """A future's result, polled so a stop is noticed (None after a stop), the worker
        processes watched every :data:`WATCH_S` meanwhile (:class:`_Replace` if one must go)."""
        started, limit = self._job
        next_watch = time.monotonic() + WATCH_S
        while True:
            if self._stop.is_set():
                return None
            try:
                return future.result(timeout=0.1)
            except FuturesTimeout:
                pass
            except BrokenProcessPool:
                raise _Replace(self._cause()) from None
            if time.monotonic() >= next_watch:
                next_watch = time.monotonic() + WATCH_S
                why = self._health(started, limit)
                if why is not None:
                    raise _Replace(why)

    def stop(self) -> None:
        self._stop.set()
        self._wake.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(2.0)
        self._kill_backend()


def _samples(values: dict, x_name: str, xs, y_name: str, ys) -> float:
    """Samples of the map's longest point (its duration or rate may be an axis)."""
    v = {k: float(values[k]) for k in ("duration_s", "sample_rate_hz")}
    for name, axis in ((x_name, xs), (y_name, ys)):
        if name in v:
            v[name] = float(np.max(axis))
    return v["duration_s"] * v["sample_rate_hz"]


class MapPanel:
    """The folder with the map's choices, the image and the go-to buttons (bearing)."""

    def __init__(self, gui: Any, tab: Any, views: dict, system: str = "bearing", order: float | None = None,
                 worker: MapWorker | None = None, prestart_s: float | None = None):
        self.system = system
        #: start the map processes once the machine has been shown this long (None: at the first
        #: map): after the page's own start, which needs the two cores (app/server.py main)
        self.prestart_s = prestart_s
        self._shown_since: float | None = None
        self.view = views[system]
        self.space = self.view.controls.space
        self.worker = worker if worker is not None else MapWorker()
        names = [p.name for p in self.space if p.kind in ("float", "int") and p.name in self.view.controls.handles]
        x0, y0 = DEFAULT_AXES.get(system, (names[0], names[1]))
        #: the page shows labels (k_g · …), never identifiers; these map them back
        self._name_of = {self.space[n].label: n for n in names}
        self._metric_of = {label: path for path, label in live_map.METRICS[system].items()}
        labels = list(self._name_of)
        with tab:
            self.folder = gui.add_folder("parameter map", expand_by_default=True, order=order)
            with self.folder:
                self.x = gui.add_dropdown("x", labels, initial_value=self.space[x0].label,
                                          hint="parameter along the map's x axis")
                self.y = gui.add_dropdown("y", labels, initial_value=self.space[y0].label,
                                          hint="parameter along the map's y axis")
                self.span = gui.add_dropdown("span", list(live_map.SPANS), initial_value="±50 %",
                                             hint="range around the current values (clipped to the allowed range)")
                self.metric = gui.add_dropdown("colour", list(self._metric_of),
                                               initial_value=next(iter(self._metric_of)),
                                               hint="the simulated metric shown at stable points (lower is better)")
                self.compute_button = gui.add_button("compute map")
                self.text = gui.add_markdown("*no map yet: choose x and y and press **compute map***")
                self.image = gui.add_image(np.full((40, 40, 3), 240, np.uint8), format="png")
                self.best_button = gui.add_button("go to the best point", disabled=True)
                n = live_map.DEFAULT_N
                self.i = gui.add_slider("i (x index)", 0, n - 1, 1, n // 2, hint="column of the map, 0 = lowest x")
                self.j = gui.add_slider("j (y index)", 0, n - 1, 1, n // 2, hint="row of the map, 0 = lowest y")
                self.goto_button = gui.add_button("go to point (i, j)", disabled=True)
        self.n = live_map.DEFAULT_N          # points per axis
        self._want_compute = False
        self._want_goto: Any = None
        self._shown_serial = -1
        self._shown_current: tuple | None = None
        self._say: str | None = None
        self.compute_button.on_click(lambda _: setattr(self, "_want_compute", True))
        self.best_button.on_click(lambda _: setattr(self, "_want_goto", "best"))
        self.goto_button.on_click(lambda _: setattr(self, "_want_goto", (self.i.value, self.j.value)))

    # -- the sim thread ---------------------------------------------------------------------
    def update(self, run: Any, active: str) -> None:
        """At a publish of the active machine: start a requested map, go to a requested point,
        and draw the newest map with the current point."""
        visible = active == self.system
        if self.folder.visible != visible:
            self.folder.visible = visible
        if not visible or run.system.name != self.system:
            return
        values = run.values
        if self.prestart_s is not None:
            now = time.monotonic()
            if self._shown_since is None:
                self._shown_since = now
            elif now - self._shown_since >= self.prestart_s:
                self.prestart_s = None
                self.worker.prepare(self.system, values)
        if self._want_compute:
            self._want_compute = False
            self._start(values)
        goto, self._want_goto = self._want_goto, None
        with self.worker._lock:
            res, picture, serial = self.worker.result, self.worker.picture, self.worker.serial
        if goto is not None and res is not None:
            self._goto(res, goto)
        current = None if res is None else (float(values[res.x_name]), float(values[res.y_name]))
        if res is not None and (serial != self._shown_serial or current != self._shown_current):
            self.image.image = render(res, picture, current)
            self.best_button.disabled = res.best() is None
            self.goto_button.disabled = False
            self._shown_current = current
        self._shown_serial = serial
        text = self._status(res, current, picture)
        if text != self.text.content:
            self.text.content = text

    def _start(self, values: dict) -> None:
        x, y = self._name_of.get(self.x.value), self._name_of.get(self.y.value)
        metric = self._metric_of.get(self.metric.value)
        if x is None or y is None or metric is None:   # the value guard lets only options through
            self._say = "choose x, y and the colour from their lists"
            return
        if x == y:
            self._say = "x and y must be two different parameters"
            return
        try:
            span = live_map.SPANS[self.span.value]
            xs = live_map.axis_values(self.space, x, float(values[x]), span, self.n)
            ys = live_map.axis_values(self.space, y, float(values[y]), span, self.n)
        except (ParamError, KeyError) as exc:
            self._say = clip(str(exc))   # this program's own message (names and numbers), clipped
            return
        self._say = None
        self.worker.request(self.system, dict(values), x, xs, y, ys, metric,
                            (self.space[x].label, self.space[y].label, self.metric.value))

    def _goto(self, res: live_map.MapResult, goto: Any) -> None:
        if goto == "best":
            ij = res.best()
            if ij is None:
                self._say = self._no_best(res)
                return
        else:
            ij = (int(goto[0]), int(goto[1]))
        try:
            point = res.point(*ij)
        except ParamError as exc:
            self._say = clip(str(exc))   # this program's own message (names and numbers), clipped
            return
        self._say = f"set {', '.join(f'{self._sym(k)} = {v:g}' for k, v in point.items())} (point {ij})"
        controls = self.view.controls
        for name, value in point.items():   # through the inputs: the same path as a user's input
            h = controls.handles[name]
            h.value = number_input.shown(value) if name in controls.text_numbers else value

    def _status(self, res: live_map.MapResult | None, current: tuple | None, picture: tuple | None) -> str:
        w = self.worker
        lines = []
        if self._say:
            lines.append(self._say)
        restarting = w.restarting
        if restarting:
            lines.append(f"*map processes restarting ({restarting})…*")
        elif w.preparing_only:
            pass                      # started before any map was asked for: nothing to wait for
        elif w.state == "starting":
            lines.append("*starting the map process (once: it imports the models)…*")
        elif w.busy:
            lines.append(f"*computing a {self.n} × {self.n} map…*")
        if w.note and not restarting and not w.error:
            lines.append(f"watchdog: {w.note}")
        if w.error:
            lines.append(f"map failed: {literal(w.error)}")
        if res is None:
            return "\n\n".join(lines) or "*no map yet: choose x and y and press **compute map***"
        rng = res.colour_range()
        n = res.value.size
        xl, yl = self._sym(res.x_name), self._sym(res.y_name)
        lines.append(f"**{yl}** ↑ {res.ys[0]:g} … {res.ys[-1]:g} over **{xl}** → "
                     f"{res.xs[0]:g} … {res.xs[-1]:g}; {n} runs in {res.elapsed_s:.1f} s in the map process"
                     + (f" ({w.seconds:.1f} s from the request)" if w.seconds is not None else ""))
        scale = (f"{fmt(rng[0], '', 4)} … {fmt(rng[1], '', 4)} on the colour bar (the stable points up to their "
                 f"{live_map.SCALE_QUANTILE:.0%} quantile; above: its top colour)" if rng else "no stable point")
        lines.append(f"colour: {live_map.METRICS[self.system][res.metric]}, {scale}; ring: the current values")
        best = res.best()
        if best is not None:
            i, j = best
            ref = res.reference()
            than = (f", against {fmt(res.value[ref[1], ref[0]], '', 4)} at the current values"
                    if ref is not None and res.ok[ref[1], ref[0]] else "")
            lines.append(f"best point ({i}, {j}, white frame): {xl} = {res.xs[i]:g}, {yl} = {res.ys[j]:g}, "
                         f"{fmt(res.value[j, i], '', 4)}{than}")
        else:
            lines.append(self._no_best(res))
        if current is not None and picture is not None:
            _, _, inside = position_px(res, picture[1], *current)
            if not inside:
                lines.append("the current values are outside this map (ring at the edge, orange)")
        return "\n\n".join(lines)

    @staticmethod
    def _no_best(res: live_map.MapResult) -> str:
        if not res.ok.any():
            return "no point of this map is stable both ways"
        return (f"no best point: no stable point is lower than the current values' by more than the metric's noise "
                f"({fmt(res.noise, '', 3)})")

    def _sym(self, name: str) -> str:
        return self.space[name].symbol or self.space[name].label

    def stop(self) -> None:
        self.worker.stop()
