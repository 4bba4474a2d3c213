"""Keeps the linear analysis of the current values up to date, off the simulation thread.

:class:`AnalysisWorker` is a thread that owns one child process (``python -m app.stability``,
where python-control is imported and every number is computed by ``maglev_core.analysis``).

* :meth:`submit` (any thread: the views' analysis hooks, called by the sim thread) stores the
  newest values of a machine and wakes the worker. Only the newest request matters: older
  ones are dropped unread (coalescing).
* The worker runs the machine's jobs (:data:`app.stability.JOBS`, fast first: badge, then the
  k_g locus, the RC speed bands, the k_g range), each one once per set of values it depends on
  (results are cached, so a speed change does not recompute the k_g locus, and a gain change
  back to an earlier value is instant). Between jobs it checks for a newer request; a job
  that is already stale and still running after :data:`STALE_KILL_S` is abandoned (the child
  is restarted), so a slow case (a long delay line at a low speed) cannot hold the badge up.
* :meth:`snapshot` (the sim thread, at each publish) returns the newest results; the sim
  thread alone writes them into GUI handles.
"""

from __future__ import annotations

import itertools
import os
import pickle
import select
import subprocess
import sys
import threading
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .stability import JOBS, cache_key

STALE_KILL_S = 3.0       # abandon a superseded job that has run this long
CACHE_SIZE = 64


@dataclass
class Result:
    """One job's newest result for a machine (``values_key``: what it was computed from)."""

    kind: str
    data: Any
    error: str | None
    values_key: tuple
    seconds: float          # child compute + transfer time
    done_at: float          # time.monotonic()


@dataclass
class MachineState:
    request: dict | None = None          # newest values not yet fully analysed
    request_t: float = 0.0
    serial: int = 0                      # bumps on every submit
    results: dict = field(default_factory=dict)   # kind -> Result (newest, may be for older values)
    busy_with: str | None = None


class AnalysisWorker(threading.Thread):
    def __init__(self):
        super().__init__(name="maglev-analysis", daemon=True)
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._stop_event = threading.Event()
        self._machines: dict[str, MachineState] = {}
        self._cache: OrderedDict = OrderedDict()
        self._proc: subprocess.Popen | None = None
        self._ids = itertools.count(1)
        self.ready = threading.Event()         # the child has imported the analysis
        self.fatal: str | None = None
        self.jobs_done = 0
        self.latencies: list[tuple[str, float]] = []   # (kind, submit -> result) seconds

    # -- any thread ---------------------------------------------------------------------
    def submit(self, system: str, values: dict) -> None:
        with self._lock:
            m = self._machines.setdefault(system, MachineState())
            m.request = dict(values)
            m.request_t = time.monotonic()
            m.serial += 1
        self._wake.set()

    def snapshot(self, system: str) -> tuple[dict, bool]:
        """(kind -> Result, still working on newer values?)"""
        with self._lock:
            m = self._machines.get(system)
            if m is None:
                return {}, False
            return dict(m.results), m.request is not None

    def stop(self, timeout: float = 2.0) -> None:
        self._stop_event.set()
        self._wake.set()
        if self.is_alive() and threading.current_thread() is not self:
            self.join(timeout)
        self._kill()

    def wait_idle(self, system: str, timeout: float) -> bool:
        """Block until every job for the newest values of ``system`` is done (tests)."""
        end = time.monotonic() + timeout
        while True:
            with self._lock:
                m = self._machines.get(system)
                if m is not None and m.request is None and m.busy_with is None:
                    return True
            if time.monotonic() >= end:
                return False
            time.sleep(0.005)

    # -- the worker thread -------------------------------------------------------------
    def run(self) -> None:
        try:
            self._spawn()
        except Exception as exc:  # noqa: BLE001 - shown in the page
            self.fatal = f"analysis process did not start: {exc}"
            return
        while not self._stop_event.is_set():
            self._wake.wait(0.5)
            self._wake.clear()
            while not self._stop_event.is_set() and self._work_once():
                pass

    def _pending(self) -> tuple[str, MachineState, dict, int] | None:
        with self._lock:
            for name, m in self._machines.items():
                if m.request is not None:
                    return name, m, m.request, m.serial
        return None

    def _work_once(self) -> bool:
        """Run the next job of the newest request; False when nothing is pending."""
        item = self._pending()
        if item is None:
            return False
        system, m, values, serial = item
        for kind in JOBS.get(system, ()):
            key = cache_key(kind, values)
            with self._lock:
                have = m.results.get(kind)
            if have is not None and have.values_key == key:
                continue
            if key in self._cache:
                res = self._cache[key]
                self._cache.move_to_end(key)
            else:
                with self._lock:
                    m.busy_with = kind
                res = self._run(kind, values, key, system, serial)
                with self._lock:
                    m.busy_with = None
                if res is None:          # abandoned (stale) or the child died: start over
                    return True
                self._cache[key] = res
                while len(self._cache) > CACHE_SIZE:
                    self._cache.popitem(last=False)
            with self._lock:
                m.results[kind] = res
                self.latencies.append((kind, time.monotonic() - m.request_t))
                del self.latencies[:-200]
                if m.serial != serial:    # newer values arrived: restart with them
                    return True
        with self._lock:
            if m.serial == serial:
                m.request = None
        return True

    def _run(self, kind: str, values: dict, key: tuple, system: str, serial: int) -> Result | None:
        proc = self._proc
        if proc is None or proc.poll() is not None:
            self._spawn()
            proc = self._proc
        job_id = next(self._ids)
        t0 = time.monotonic()
        try:
            pickle.dump((job_id, kind, values), proc.stdin)
            proc.stdin.flush()
        except (BrokenPipeError, OSError):
            self._kill()
            return None
        while True:
            r, _, _ = select.select([proc.stdout], [], [], 0.05)
            if r:
                try:
                    got_id, got_kind, data, error = pickle.load(proc.stdout)
                except (EOFError, pickle.UnpicklingError, OSError):
                    self._kill()
                    return Result(kind, None, "the analysis process ended", key, 0.0, time.monotonic())
                if got_id == job_id:
                    self.jobs_done += 1
                    return Result(kind, data, error, key, time.monotonic() - t0, time.monotonic())
                continue
            if self._stop_event.is_set():
                return None
            with self._lock:
                stale = self._machines[system].serial != serial
            if stale and time.monotonic() - t0 > STALE_KILL_S:
                self._kill()             # superseded and slow: restart the child
                return None

    def _spawn(self) -> None:
        self._kill()
        env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1",
                   MPLBACKEND="Agg")
        root = str(Path(__file__).resolve().parent.parent)
        env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        self._proc = subprocess.Popen([sys.executable, "-m", "app.stability"], stdin=subprocess.PIPE,
                                      stdout=subprocess.PIPE, cwd=root, env=env)
        tag = pickle.load(self._proc.stdout)     # blocks this thread only, until the import is done
        if tag[0] != "ready":
            raise RuntimeError(f"unexpected first message {tag!r}")
        self.ready.set()

    def _kill(self) -> None:
        proc, self._proc = self._proc, None
        if proc is None:
            return
        try:
            proc.stdin.close()
        except OSError:
            pass
        if proc.poll() is None:
            proc.kill()
        try:
            proc.wait(1.0)
        except subprocess.TimeoutExpired:
            pass


__all__ = ["AnalysisWorker", "Result", "STALE_KILL_S"]
