"""The one thread that owns the simulators.

It advances the active machine's :class:`~maglev_core.simulator.Simulator` at true real
time (times a speed factor), independent of how fast any browser draws; it carries out the
requests GUI callbacks queued (:mod:`app.request_queue`) before the next step; and ~30 times
a second it writes every scene and plot handle inside one ``server.atomic()`` block, so all
tabs see one consistent frame. An exception is caught, shown in the page, and the run
pauses; the server keeps serving.

Data flows one way. GUI callbacks → :class:`~app.request_queue.RequestQueue` → this thread →
the :class:`Page` (handles) and the analysis (``analyse``). The page is only told: every
frame (:meth:`Page.render`), what happened (:meth:`Page.changed` with an :class:`Event`), and
the page-only requests (:meth:`Page.view`); it reads the :class:`SimState` it is given and
never calls back into this thread. New values reach the analysis by one route:
:meth:`SimThread._offer`, after the requests of a tick are applied.
"""

from __future__ import annotations

import collections
import enum
import math
import threading
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol

import numpy as np

from maglev_core.simulator import Simulator

from .buffer import TraceBuffer
from .timeline import Timeline
from .preset_catalog import PresetCatalog
from .request_queue import PAGE_KINDS, Kind, Request, RequestQueue

PUBLISH_HZ = 30.0
RECORD_S = 5.0          # seconds of every channel kept for the plots and the CSV
MAX_BURST_S = 0.25      # never simulate more than this much wall time in one tick (no spiral)
#: before a machine's first build, "building…" must have left for every connected page; the
#: longest wait for that (a page that stopped reading does not hold the build up)
BUILDING_SEND_CEILING_S = 1.0


def wait_sent(server, ceiling_s: float = BUILDING_SEND_CEILING_S) -> bool:
    """Flush and block until every connected page's connection has taken all the messages queued
    so far (viser advances a per-connection cursor as it takes a window to send), or
    ``ceiling_s``. True when they all have (also with no page connected)."""
    server.flush()
    ws = getattr(server, "_websock_server", None)
    buffer = ws.get_message_buffer() if ws is not None else None
    if buffer is None:
        return True
    last = buffer.message_counter - 1
    deadline = time.monotonic() + ceiling_s
    while any(cursor < last for cursor in list(buffer.generator_cursors.values())):
        if time.monotonic() > deadline:
            return False
        time.sleep(0.002)      # a poll interval: the event loop thread takes the window meanwhile
    return True


@dataclass
class Run:
    """One machine: its desired values (the truth a reset rebuilds from), simulator, recording.
    ``version`` counts changes of ``values`` (the sim thread offers a new version to the analysis)."""

    system: Any                      # maglev_core.systems.System
    values: dict
    sim: Simulator | None = None
    buffer: TraceBuffer | None = None
    pending_reset: set = field(default_factory=set)   # non-live names changed since the last reset
    version: int = 0
    timeline: Timeline | None = None  # the last 60 s and its marks (issue 27; app/timeline.py)

    def replace_values(self, values: dict) -> None:
        self.values = dict(values)
        self.version += 1

    def rebuild(self) -> None:
        self.sim = self.system.Simulator(self.values)
        cap = int(RECORD_S / self.sim.dt_s)
        if self.buffer is None or self.buffer.capacity != cap:
            self.buffer = TraceBuffer(cap)
            self.timeline = Timeline(self.buffer, self.sim.dt_s)
        else:
            self.buffer.clear()
            self.timeline.clear()
        self.pending_reset.clear()


class Happened(enum.Enum):
    """What the page is told about (:class:`Event`)."""

    VALUES = "values"        # the run's values were replaced and its simulator rebuilt: show them
    SYSTEM = "system"        # the active machine changed
    BUILDING = "building"    # a machine's first simulator is built next (its kernels load)
    ERROR = "error"          # the run stopped with an error (detail: the traceback), or None: cleared
    ACTION = "action"        # a simulator action was triggered (detail: its name)


@dataclass(frozen=True)
class Event:
    what: Happened
    run: Run
    detail: Any = None


@dataclass(frozen=True)
class SimState:
    """What the page may read about the simulation, in the frame it is given."""

    active: str
    run: Run                 # the active machine's
    speed: float
    running: bool
    error: str | None
    frames: int              # frames published so far
    stats: dict


class Page(Protocol):
    """What the sim thread writes to (app/dashboard.py). Called on the sim thread only, inside
    ``server.atomic()``. It never calls back into the sim thread."""

    def render(self, state: SimState) -> None: ...
    def changed(self, event: Event, state: SimState) -> None: ...
    def view(self, request: Request, state: SimState) -> None: ...


class SimThread(threading.Thread):
    def __init__(self, server, runs: dict[str, Run], active: str, page: Page, requests: RequestQueue,
                 presets: PresetCatalog, analyse: Callable[[str, dict], None] | None = None,
                 publish_hz: float = PUBLISH_HZ):
        super().__init__(name="maglev-sim", daemon=True)
        self.server, self.runs, self.active, self.page = server, runs, active, page
        self.requests, self.presets, self.analyse = requests, presets, analyse
        self.period = 1.0 / publish_hz
        self.speed = 1.0
        self.running = True
        self.error: str | None = None
        self._stop_event = threading.Event()
        self._build: str | None = None      # a machine whose first simulator is built after "building…" is sent
        self._offered: dict[str, int] = {}  # machine -> the values version last given to the analysis
        self._debt_s = 0.0
        self._history: collections.deque = collections.deque(maxlen=int(3 * publish_hz))
        self.frames = 0
        self.param_changes = 0      # applied SET requests (tests and the benchmark read it)
        self.coalesced = 0          # SET requests dropped for a newer value of the same parameter
        self._set_stamp: float | None = None
        self.set_latencies: collections.deque = collections.deque(maxlen=100)
        self._handlers: dict[Kind, Callable[[Request], None]] = {
            Kind.SET: self._set, Kind.TRIGGER: self._trigger, Kind.RUN: lambda r: self._run_flag(True),
            Kind.PAUSE: lambda r: self._run_flag(False), Kind.RUN_PAUSE: lambda r: self._run_flag(not self.running),
            Kind.RESET: lambda r: self._reset(self.runs[self.active]),
            Kind.SPEED: self._speed, Kind.SYSTEM: lambda r: self._switch(r.value), Kind.PRESET: self._preset,
            Kind.PAPER_VALUES: self._paper_values, Kind.SETUP: self._setup,
        }
        missing = set(Kind) - PAGE_KINDS - set(self._handlers)
        assert not missing, f"requests without a handler: {missing}"

    # -- for tests and scripts: the same queue the GUI callbacks use -------------------
    def set_param(self, system: str, name: str, value: Any) -> None:
        self.requests.set_param(system, name, value)

    def trigger(self, system: str, action: str) -> None:
        self.requests.trigger(system, action)

    def command(self, kind: Kind | str, value: Any = None) -> None:
        self.requests.command(kind, value)

    def stop(self, timeout: float = 1.0) -> None:
        self._stop_event.set()
        self.requests.wake()
        if self.is_alive() and threading.current_thread() is not self:
            self.join(timeout)

    # -- the loop ---------------------------------------------------------------------
    def run(self) -> None:
        last = time.monotonic()
        next_publish = last
        while not self._stop_event.is_set():
            try:
                self._drain()
                now = time.monotonic()
                wall = now - last
                last = now
                advanced = self._step(wall)
                self._history.append((now, wall, advanced))
                if now >= next_publish:
                    self._publish()
                    next_publish = max(next_publish + self.period, now + 0.2 * self.period)
            except Exception:  # noqa: BLE001 - shown to the user, never swallowed
                self._fail(traceback.format_exc())
            # sleep until the next frame, or until a request arrives: it is then applied at
            # once and the simulation steps up to now (the frame still goes out on schedule),
            # so a slider change is in the simulation ~half a frame earlier on average
            self.requests.wait(next_publish - time.monotonic())

    def tick(self, wall_s: float) -> None:
        """One iteration as the loop does it, for ``wall_s`` of wall time (tests drive this
        directly, without starting the thread)."""
        try:
            self._drain()
            self._history.append((time.monotonic(), wall_s, self._step(wall_s)))
            self._publish()
        except Exception:  # noqa: BLE001
            self._fail(traceback.format_exc())

    def state(self) -> SimState:
        return SimState(self.active, self.runs[self.active], self.speed, self.running and not self.error,
                        self.error, self.frames, self.stats())

    def _tell(self, what: Happened, run: Run, detail: Any = None) -> None:
        self.page.changed(Event(what, run, detail), self.state())

    def _fail(self, text: str) -> None:
        self.error = text
        self.running = False
        try:
            with self.server.atomic():
                self._tell(Happened.ERROR, self.runs[self.active], text)
        except Exception:  # noqa: BLE001 - the page is unreachable; print for the console
            print(text)

    def _step(self, wall_s: float) -> float:
        run = self.runs[self.active]
        if not self.running or self.error or run.sim is None:
            self._debt_s = 0.0
            return 0.0
        sim = run.sim
        want = min(wall_s, MAX_BURST_S) * self.speed + self._debt_s
        n = int(want / sim.dt_s)
        self._debt_s = want - n * sim.dt_s
        if n <= 0:
            return 0.0
        traces = sim.advance(n)
        bad = [k for k, v in traces.items() if not np.all(np.isfinite(v))]
        if bad:
            raise FloatingPointError(f"the simulation produced non-finite values in {', '.join(bad)}")
        run.buffer.append(traces)
        run.timeline.record(traces, sim.status())
        return n * sim.dt_s

    def _drain(self) -> None:
        for r in self._batch():
            with self.server.atomic():
                if r.kind in PAGE_KINDS:
                    self.page.view(r, self.state())
                else:
                    self._handlers[r.kind](r)
            if self._build is not None:   # a machine's first simulator, after "building…"
                name, self._build = self._build, None
                wait_sent(self.server)    # "building…" goes out first, and stays while it is built
                run = self.runs[name]
                run.rebuild()             # outside atomic(): an atomic block holds every message back
                with self.server.atomic():
                    self._reset(run, built=True)
        self._offer()

    def _batch(self) -> list[Request]:
        """Every request queued so far, with the parameter changes coalesced: of the SETs of one
        parameter between two other requests only the newest is kept (in the place of the first),
        so a dragged slider's burst of values costs one change per tick and never a backlog of
        stale values; a request of another kind (reset, preset …) keeps its order with them."""
        batch: list[Request] = []
        newest: dict[tuple, int] = {}       # (system, name) -> its SET's index in batch
        while (r := self.requests.take()) is not None:
            if r.kind is not Kind.SET:
                newest.clear()              # a barrier: a SET after it is not merged with one before
                batch.append(r)
            elif (key := (r.system, r.name)) in newest:
                batch[newest[key]] = r
                self.coalesced += 1
            else:
                newest[key] = len(batch)
                batch.append(r)
        return batch

    def _offer(self) -> None:
        """The one route by which values reach the analysis: the active machine's values,
        whenever their version differs from the one last offered."""
        run = self.runs[self.active]
        if self.analyse is not None and self._offered.get(self.active) != run.version:
            self._offered[self.active] = run.version
            self.analyse(self.active, dict(run.values))

    # -- the requests -----------------------------------------------------------------
    def _set(self, r: Request) -> None:
        run = self.runs[r.system]
        self._set_stamp = r.stamp
        if run.values.get(r.name) == r.value:
            return
        run.values[r.name] = r.value
        run.version += 1
        self.param_changes += 1
        if run.system.space[r.name].live and run.sim is not None:
            run.sim.set(r.name, r.value)
            if run.timeline is not None:
                run.timeline.mark("set", f"{r.name} = {r.value}")
        else:
            run.pending_reset.add(r.name)

    def _trigger(self, r: Request) -> None:
        run = self.runs[r.system]
        if run.sim is not None and r.system == self.active:
            run.sim.trigger(r.name)
            if run.timeline is not None:
                run.timeline.mark("action", r.name)
            self._tell(Happened.ACTION, run, r.name)

    def _run_flag(self, running: bool) -> None:
        self.running = running

    def _speed(self, r: Request) -> None:
        self.speed = float(r.value)
        self._debt_s = 0.0

    def _preset(self, r: Request) -> None:
        found = self.presets.resolve(r.value)
        if found is not None:     # a label not offered loads nothing (validation refuses it first)
            self._load_values(*found)

    def _paper_values(self, r: Request) -> None:
        self._load_values(self.active, self.presets.reference(self.active))

    def _setup(self, r: Request) -> None:
        if r.system in self.runs:
            self.presets.loaded_setup(r.system, r.name)
            self._load_values(r.system, r.value)

    def _load_values(self, system: str, values: dict) -> None:
        if system in self.runs:
            self._switch(system)
            self.runs[system].replace_values(values)
            if self._build != system:   # else: built with these values right after "building…"
                self._reset(self.runs[system])

    def _switch(self, name: str) -> None:
        if name == self.active or name not in self.runs:
            return
        self.active = name
        self._debt_s = 0.0
        self._tell(Happened.SYSTEM, self.runs[name])
        if self.runs[name].sim is None:
            self._tell(Happened.BUILDING, self.runs[name])
            self._build = name

    def _reset(self, run: Run, built: bool = False) -> None:
        self.error = None
        self._tell(Happened.ERROR, run, None)
        if not built:
            run.rebuild()
        self._tell(Happened.VALUES, run)
        self._debt_s = 0.0

    def _publish(self) -> None:
        with self.server.atomic():
            self.page.render(self.state())
        self.frames += 1
        if self._set_stamp is not None:   # request received -> first frame that carries it, sent
            self.set_latencies.append(time.monotonic() - self._set_stamp)
            self._set_stamp = None

    # -- measurements ---------------------------------------------------------------------
    def stats(self) -> dict:
        """Achieved real-time factor and tick rate over the last ~3 s."""
        h = list(self._history)
        wall = sum(w for _, w, _ in h[1:])
        sim = sum(a for _, _, a in h[1:])
        return {
            "real_time_factor": sim / wall if wall > 0 else math.nan,
            "target_factor": self.speed if self.running else 0.0,
            "ticks_per_s": (len(h) - 1) / wall if wall > 0 else math.nan,
            "running": self.running and not self.error,
        }


__all__ = ["Event", "Happened", "Page", "Run", "SimState", "SimThread"]
