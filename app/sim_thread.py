"""The one thread that owns the simulators.

It advances the active machine's :class:`~maglev_core.simulator.Simulator` at true real
time (times a speed factor), independent of how fast any browser draws; it applies the
requests queued by GUI callbacks before the next step; and ~30 times a second it writes
every scene and plot handle inside one ``server.atomic()`` block, so all tabs see one
consistent frame. An exception is caught, shown in the page through the publisher, and
the run pauses; the server keeps serving.
"""

from __future__ import annotations

import collections
import math
import queue
import threading
import time
import traceback
from dataclasses import dataclass, field
from typing import Any, NamedTuple, Protocol

import numpy as np

from maglev_core.params import ParamError
from maglev_core.simulator import Simulator, Traces

from .buffer import TraceBuffer

PUBLISH_HZ = 30.0
RECORD_S = 5.0          # seconds of every channel kept for the plots and the CSV
MAX_BURST_S = 0.25      # never simulate more than this much wall time in one tick (no spiral)


#: run commands the sim thread carries out, and the view settings it passes to the views
COMMANDS = ("run", "pause", "reset", "speed", "system", "preset", "paper_values", "export", "values")
#: handed to the publisher (dashboard.view_setting); issue 11: compare runs, setups, presentation
VIEW_SETTINGS = ("exaggeration", "window", "hold", "clear_reference", "download_setup", "setup", "present", "dark")


class Request(NamedTuple):
    """One queued request: ``op`` "set" (Param ``kind`` of ``system`` to ``value``), "trigger"
    (action ``kind``) or "cmd" (command or view setting ``kind`` with ``value``)."""

    op: str
    system: str | None = None
    kind: str = ""
    value: Any = None
    stamp: float | None = None


@dataclass
class Run:
    """One machine: its desired values (the truth a reset rebuilds from), simulator, recording."""

    system: Any                      # maglev_core.systems.System
    values: dict
    sim: Simulator | None = None
    buffer: TraceBuffer | None = None
    pending_reset: set = field(default_factory=set)   # non-live names changed since the last reset

    def rebuild(self) -> None:
        self.sim = self.system.Simulator(self.values)
        cap = int(RECORD_S / self.sim.dt_s)
        if self.buffer is None or self.buffer.capacity != cap:
            self.buffer = TraceBuffer(cap)
        else:
            self.buffer.clear()
        self.pending_reset.clear()


class Publisher(Protocol):
    """What the thread writes to (the dashboard). All calls happen on the sim thread."""

    def publish(self, run: Run, stats: dict) -> None: ...
    def show_values(self, run: Run) -> None: ...
    def on_action(self, run: Run, action: str) -> None: ...
    def show_system(self, name: str) -> None: ...
    def show_error(self, text: str | None) -> None: ...
    def view_setting(self, kind: str, value: Any) -> None: ...
    def export(self, client: Any, run: Run) -> None: ...
    def load_preset(self, name: str) -> tuple[str, dict]: ...
    def reference_values(self, system: str) -> dict: ...


class SimThread(threading.Thread):
    def __init__(self, server, runs: dict[str, Run], active: str, publisher: Publisher,
                 publish_hz: float = PUBLISH_HZ):
        super().__init__(name="maglev-sim", daemon=True)
        self.server, self.runs, self.active, self.publisher = server, runs, active, publisher
        self.period = 1.0 / publish_hz
        self.speed = 1.0
        self.running = True
        self.error: str | None = None
        self._requests: queue.SimpleQueue = queue.SimpleQueue()
        self._stop_event = threading.Event()
        self._wake = threading.Event()      # a request arrived: apply it now, not at the next frame
        self._build: str | None = None      # a machine whose first simulator is built after "building…" is sent
        self._debt_s = 0.0
        self._history: collections.deque = collections.deque(maxlen=int(3 * publish_hz))
        self.frames = 0
        self.param_changes = 0      # applied set_param requests (tests and the benchmark read it)
        self._set_stamp: float | None = None
        self.set_latencies: collections.deque = collections.deque(maxlen=100)

    # -- requests: any thread ---------------------------------------------------------
    def set_param(self, system: str, name: str, value: Any) -> None:
        run = self.runs[system]
        coerced = run.system.space.coerce(name, value)
        self._requests.put(Request("set", system, name, coerced, time.monotonic()))
        self._wake.set()

    def trigger(self, system: str, action: str) -> None:
        self._requests.put(Request("trigger", system, action))
        self._wake.set()

    def command(self, kind: str, arg: Any = None) -> None:
        """Queue a run command (:data:`COMMANDS`) or a view setting (:data:`VIEW_SETTINGS`);
        anything else is an error here, in the caller's thread."""
        if kind not in COMMANDS and kind not in VIEW_SETTINGS:
            raise ValueError(f"unknown request {kind!r} (known: {', '.join(COMMANDS + VIEW_SETTINGS)})")
        self._requests.put(Request("cmd", kind=kind, value=arg))
        self._wake.set()

    def stop(self, timeout: float = 1.0) -> None:
        self._stop_event.set()
        self._wake.set()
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
            self._wake.wait(max(0.0, next_publish - time.monotonic()))
            self._wake.clear()

    def tick(self, wall_s: float) -> None:
        """One iteration as the loop does it, for ``wall_s`` of wall time (tests drive this
        directly, without starting the thread)."""
        try:
            self._drain()
            self._history.append((time.monotonic(), wall_s, self._step(wall_s)))
            self._publish()
        except Exception:  # noqa: BLE001
            self._fail(traceback.format_exc())

    def _fail(self, text: str) -> None:
        self.error = text
        self.running = False
        try:
            with self.server.atomic():
                self.publisher.show_error(text)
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
        return n * sim.dt_s

    def _drain(self) -> None:
        while True:
            try:
                r = self._requests.get_nowait()
            except queue.Empty:
                return
            with self.server.atomic():
                if r.op == "set":
                    self._apply_set(r.system, r.kind, r.value)
                    self._set_stamp = r.stamp
                elif r.op == "trigger":
                    run = self.runs[r.system]
                    if run.sim is not None and r.system == self.active:
                        run.sim.trigger(r.kind)
                        self.publisher.on_action(run, r.kind)
                else:
                    self._apply_command(r.kind, r.value)
            if self._build is not None:   # "building…" has gone out with the block above
                name, self._build = self._build, None
                with self.server.atomic():
                    self._reset(self.runs[name])

    def _apply_set(self, system: str, name: str, value: Any) -> None:
        run = self.runs[system]
        if run.values.get(name) == value:
            return
        run.values[name] = value
        self.param_changes += 1
        if run.system.space[name].live and run.sim is not None:
            run.sim.set(name, value)
        else:
            run.pending_reset.add(name)

    def _apply_command(self, kind: str, arg: Any) -> None:
        run = self.runs[self.active]
        if kind == "run":
            self.running = True
        elif kind == "pause":
            self.running = False
        elif kind == "reset":
            self._reset(run)
        elif kind == "speed":
            self.speed = float(arg)
            self._debt_s = 0.0
        elif kind == "system":
            self._switch(arg)
        elif kind == "preset":
            self._load_values(*self.publisher.load_preset(arg))
        elif kind == "values":         # (system, values): an uploaded, validated setup
            self._load_values(*arg)
        elif kind == "paper_values":
            run.values = dict(self.publisher.reference_values(self.active))
            self._reset(run)
        elif kind == "export":
            self.publisher.export(arg, run)
        elif kind in VIEW_SETTINGS:
            self.publisher.view_setting(kind, arg)
        else:
            raise ValueError(f"unknown request {kind!r}")

    def _load_values(self, system: str, values: dict) -> None:
        if system in self.runs:
            self._switch(system)
            self.runs[system].values = dict(values)
            if self._build != system:   # else: built with these values right after "building…"
                self._reset(self.runs[system])

    def _switch(self, name: str) -> None:
        if name == self.active or name not in self.runs:
            return
        self.active = name
        self._debt_s = 0.0
        self.publisher.show_system(name)
        if self.runs[name].sim is None:
            building = getattr(self.publisher, "building", None)
            if building is None:
                self._reset(self.runs[name])
            else:
                building(name)
                self._build = name

    def _reset(self, run: Run) -> None:
        self.error = None
        self.publisher.show_error(None)
        run.rebuild()
        self.publisher.show_values(run)
        self._debt_s = 0.0

    def _publish(self) -> None:
        run = self.runs[self.active]
        with self.server.atomic():
            self.publisher.publish(run, self.stats())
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


def window_of(buffer: TraceBuffer, seconds: float, dt: float) -> Traces:
    return buffer.latest(int(round(seconds / dt)))


__all__ = ["Run", "SimThread", "Publisher", "window_of", "ParamError"]
