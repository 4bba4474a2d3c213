"""Keeps the linear analysis of the current values up to date, off the simulation thread.

:class:`AnalysisWorker` runs two lanes, each a thread owning one child process
(``python -m app.stability``, where python-control is imported and every number is computed by
``maglev_core.analysis``): the *fast* lane (badge, k_g locus: tens of ms) and the *slow* lane
(RC speed sweep, k_g range: about a second), so a gain change never waits behind a sweep.

* :meth:`submit` (any thread: the views' analysis hooks, called by the sim thread) stores the
  newest values of a machine and wakes the worker. Only the newest request matters: older
  ones are dropped unread (coalescing).
* Each lane runs its share of the machine's jobs (:data:`app.stability.JOBS`), each one once per set of values it depends on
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

STALE_KILL_S = 3.0       # abandon a superseded job the child has spent this much CPU time on
CACHE_SIZE = 64
#: the watchdog: how often each lane checks its child (idle or mid-job), so a dead (SIGKILL,
#: crash) or stopped (SIGSTOP) child is replaced within this plus the kill, well inside 2 s
WATCH_S = 0.25
#: a job the child has spent this much CPU time on (seconds) without answering means a hung
#: child (the slowest real jobs, the RC speed sweep and the rotor's Campbell grid, take 1-3 s of
#: CPU): it is killed and restarted. CPU time, not wall time: on a loaded machine the child
#: (at nice 5) waits for a core: the Campbell job, 2.6 s of CPU, took 99 s of wall time at load
#: 20 on 2 cores, and was killed as hung again and again when this was wall time
HANG_S = {"fast": 30.0, "slow": 90.0}
#: a job not answered after this much wall time, whatever its CPU time, means a blocked child
HANG_WALL_S = 600.0
#: a child that has not imported the analysis by then is hung (wall time: the child runs at
#: nice 5, app/stability.py, so on a loaded machine its imports wait long for a core)
SPAWN_TIMEOUT_S = 600.0


def proc_state(pid: int) -> bytes | None:
    """The process's state letter in /proc (``b"R"``, ``b"S"``, ``b"T"`` stopped, ``b"Z"`` …);
    None when it is gone."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as fh:
            stat = fh.read()
    except OSError:
        return None
    return stat[stat.rfind(b")") + 2:][:1]


def _stopped(pid: int) -> bool:
    """True when the process is stopped (SIGSTOP / SIGTSTP: state T or t in /proc)."""
    return proc_state(pid) in (b"T", b"t")


def _cpu_s(pid: int) -> float | None:
    """CPU time (user + system, seconds) the process has used so far (None: /proc unreadable)."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as fh:
            fields = fh.read().rsplit(b")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return None


def job_cpu_s(pid: int, t0: float, cpu0: float | None) -> float:
    """The CPU time the child has spent on a job sent at ``t0`` (``time.monotonic()``), when it
    had used ``cpu0`` s; wall time where /proc cannot be read."""
    cpu = _cpu_s(pid) if cpu0 is not None else None
    return time.monotonic() - t0 if cpu is None else cpu - cpu0


def hung(pid: int, t0: float, cpu0: float | None, limit_s: float) -> bool:
    """True when the child has spent ``limit_s`` of CPU time on a job without answering (a loop),
    or :data:`HANG_WALL_S` of wall time (blocked)."""
    return job_cpu_s(pid, t0, cpu0) > limit_s or time.monotonic() - t0 > HANG_WALL_S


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
    values: dict | None = None            # newest values submitted
    request_t: float = 0.0
    serial: int = 0                       # bumps on every submit
    results: dict = field(default_factory=dict)   # kind -> Result (newest, may be for older values)


class AnalysisWorker:
    """Two lanes (thread + child process each): ``fast`` for the badge and the locus (tens of
    ms), ``slow`` for the speed sweep and the k_g range (~1 s), so a gain change never waits
    behind a sweep."""

    def __init__(self):
        self._lock = threading.Lock()
        self._machines: dict[str, MachineState] = {}
        self._cache: OrderedDict = OrderedDict()
        self.latencies: list[tuple[str, float]] = []   # (kind, submit -> result) seconds
        self.lanes = [_Lane(self, "fast", FAST_JOBS), _Lane(self, "slow", None)]
        self.ready = self.lanes[0].ready              # the fast child has imported the analysis

    @property
    def fatal(self) -> str | None:
        return next((lane.fatal for lane in self.lanes if lane.fatal), None)

    @property
    def restarting(self) -> str | None:
        """Why a child is being replaced right now (the page says "analysis restarting")."""
        return next((lane.restarting for lane in self.lanes if lane.restarting), None)

    @property
    def restarts(self) -> int:
        return sum(lane.restarts for lane in self.lanes)

    @property
    def _proc(self) -> subprocess.Popen | None:
        return self.lanes[0]._proc

    @property
    def jobs_done(self) -> int:
        return sum(lane.jobs_done for lane in self.lanes)

    def start(self) -> None:
        for lane in self.lanes:
            lane.start()

    # -- any thread ---------------------------------------------------------------------
    def submit(self, system: str, values: dict) -> None:
        with self._lock:
            m = self._machines.setdefault(system, MachineState())
            m.values = dict(values)
            m.request_t = time.monotonic()
            m.serial += 1
        for lane in self.lanes:
            lane.wake.set()

    def _busy(self, system: str) -> bool:
        m = self._machines.get(system)
        return m is not None and any(lane.owes(system, m) for lane in self.lanes)

    def snapshot(self, system: str) -> tuple[dict, bool]:
        """(kind -> Result, still working on newer values?)"""
        with self._lock:
            m = self._machines.get(system)
            if m is None:
                return {}, False
            return dict(m.results), self._busy(system)

    def wait_idle(self, system: str, timeout: float) -> bool:
        """Block until every job for the newest values of ``system`` is done (tests)."""
        end = time.monotonic() + timeout
        while True:
            with self._lock:
                if system in self._machines and not self._busy(system):
                    return True
            if time.monotonic() >= end:
                return False
            time.sleep(0.005)

    def report(self, system: str, values: dict, preset: str, overrides: dict,
               progress=None, timeout: float = HANG_WALL_S) -> tuple[bytes | None, str | None]:
        """The standards report (``maglev report``'s HTML, :mod:`maglev_core.report`) of ``values``,
        made in the slow lane's child between its jobs; blocks the calling thread (not the sim
        thread: app/report_job.py's worker) until it is done. ``progress(stage)`` is called with
        each stage the child reports. Returns (html bytes, None) or (None, why)."""
        slow = self.lanes[1]
        job = _ReportJob((system, dict(values), preset, dict(overrides)), progress)
        with self._lock:
            if slow.report_job is not None:
                return None, "a report is being made; try again in a moment"
            slow.report_job = job
        slow.wake.set()
        if not job.done.wait(timeout):
            return None, f"no report after {timeout:g} s"
        return job.result, job.error

    def stop(self, timeout: float = 2.0) -> None:
        for lane in self.lanes:
            lane.stop_event.set()
            lane.wake.set()
        for lane in self.lanes:
            if lane.is_alive() and threading.current_thread() is not lane:
                lane.join(timeout)
            lane._kill()


FAST_JOBS = frozenset({"badge", "bode", "locus", "table_badge", "campbell"})


@dataclass
class _ReportJob:
    """One standards report for the slow lane: its arguments, progress callback and outcome."""

    args: tuple
    progress: Any = None
    done: threading.Event = field(default_factory=threading.Event)
    result: bytes | None = None
    error: str | None = None


class _Lane(threading.Thread):
    def __init__(self, owner: AnalysisWorker, name: str, kinds: frozenset | None):
        super().__init__(name=f"maglev-analysis-{name}", daemon=True)
        self.owner, self.kinds = owner, kinds
        self.wake = threading.Event()
        self.stop_event = threading.Event()
        self.ready = threading.Event()
        self.fatal: str | None = None
        self.restarting: str | None = None
        self.restarts = 0
        self.jobs_done = 0
        self._done: dict[str, int] = {}      # machine -> serial fully handled by this lane
        self._busy_serial: dict[str, int] = {}
        self._proc: subprocess.Popen | None = None
        self._ids = itertools.count(1)
        self.report_job: _ReportJob | None = None     # (owner's lock) the slow lane's pending report

    def my_jobs(self, system: str) -> tuple[str, ...]:
        return tuple(k for k in JOBS.get(system, ()) if (self.kinds is None and k not in FAST_JOBS)
                     or (self.kinds is not None and k in self.kinds))

    def owes(self, system: str, m: MachineState) -> bool:   # (owner's lock held)
        return bool(self.my_jobs(system)) and self._done.get(system) != m.serial

    def run(self) -> None:
        try:
            self._spawn()
        except Exception as exc:  # noqa: BLE001 - shown in the page
            self.fatal = f"analysis process did not start: {exc}"
            return
        while not self.stop_event.is_set():
            self.wake.wait(WATCH_S)
            self.wake.clear()
            self._watch()
            while not self.stop_event.is_set() and self._work_once():
                self._watch()

    # -- the watchdog ---------------------------------------------------------------------
    def _health(self) -> str | None:
        """Why the child cannot serve (None: it can)."""
        proc = self._proc
        if proc is None:
            return "its process was not running"
        if proc.poll() is not None:
            return f"its process ended (exit code {proc.returncode})"
        if _stopped(proc.pid):
            return "its process was stopped"
        return None

    def _watch(self) -> None:
        why = self._health()
        if why is None or self.stop_event.is_set():
            return
        self.restarting = why
        self.restarts += 1
        try:
            self._spawn()
        except Exception as exc:  # noqa: BLE001 - shown in the page
            self.fatal = f"analysis process did not restart: {exc}"
            return
        finally:
            with self.owner._lock:   # recompute this lane's share for the current values
                self._done.clear()
                for m in self.owner._machines.values():
                    for kind in [k for k, r in m.results.items() if r.error and k in self._kinds_of(m)]:
                        del m.results[kind]
        self.restarting = None

    def _kinds_of(self, m: MachineState) -> set:
        return {k for name, mm in self.owner._machines.items() if mm is m for k in self.my_jobs(name)}

    def _report_once(self) -> bool:
        """Make the pending standards report, if any (the slow lane, before its next job)."""
        with self.owner._lock:
            job = self.report_job
        if job is None:
            return False
        res = self._run("report", job.args, ("report",), None, 0, progress=job.progress)
        if res is None:          # the child died or hung: once more with a fresh child, then give up
            self._watch()
            res = self._run("report", job.args, ("report",), None, 0, progress=job.progress)
        if res is None:
            job.error = "the analysis process stopped while making the report"
        elif res.error is not None:
            job.error = res.error.strip().splitlines()[-1]
        else:
            job.result = res.data
        with self.owner._lock:
            self.report_job = None
        job.done.set()
        return True

    def _work_once(self) -> bool:
        """Run this lane's jobs for the newest values of a machine; False when nothing is owed."""
        if self.kinds is None and self._report_once():
            return True
        o = self.owner
        with o._lock:
            item = next(((name, m, m.values, m.serial) for name, m in o._machines.items() if self.owes(name, m)), None)
        if item is None:
            return False
        system, m, values, serial = item
        for kind in self.my_jobs(system):
            key = cache_key(kind, values)
            with o._lock:
                have = m.results.get(kind)
                cached = o._cache.get(key)
            if have is not None and have.values_key == key:
                continue
            res = cached
            if res is None:
                self._yield_to_fast_lane(system)
                res = self._run(kind, values, key, system, serial)
                if res is None:          # abandoned (stale) or the child died: start over
                    return True
                if res.error is None:
                    with o._lock:
                        o._cache[key] = res
                        while len(o._cache) > CACHE_SIZE:
                            o._cache.popitem(last=False)
            with o._lock:
                m.results[kind] = res
                o.latencies.append((kind, time.monotonic() - m.request_t))
                del o.latencies[:-200]
                if m.serial != serial:    # newer values arrived: restart with them
                    return True
        with o._lock:
            self._done[system] = serial
        return True

    def _yield_to_fast_lane(self, system: str, limit_s: float = 0.5) -> None:
        """The slow lane starts a job only once the badge of the newest values is out (2 cores:
        the sweep would otherwise halve the badge's CPU)."""
        if self.kinds is not None:
            return
        fast = self.owner.lanes[0]
        badge = next((k for k in fast.my_jobs(system)), None)      # the first fast job: the badge
        end = time.monotonic() + limit_s
        while time.monotonic() < end and not self.stop_event.is_set():
            with self.owner._lock:
                m = self.owner._machines[system]
                r = m.results.get(badge) if badge is not None else None
                if (not fast.owes(system, m) or fast.fatal
                        or (r is not None and r.values_key == cache_key(badge, m.values))):
                    return       # the badge is out (the locus' picture need not be: issue 21's ranges)
            time.sleep(0.005)

    def _run(self, kind: str, values: Any, key: tuple, system: str | None, serial: int,
             progress=None) -> Result | None:
        """Send one job to the child and wait for its reply (``system`` None: not a machine's
        job, never stale); the child's ``"progress"`` messages go to ``progress(stage)``."""
        if self._health() is not None:
            return None              # the watchdog replaces the child first
        proc = self._proc
        job_id = next(self._ids)
        t0, cpu0 = time.monotonic(), _cpu_s(proc.pid)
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
                    return None          # it died mid-job: the watchdog restarts it, the job reruns
                if got_id == job_id and got_kind == "progress":
                    if progress is not None:
                        progress(data)
                    continue
                if got_id == job_id:
                    self.jobs_done += 1
                    return Result(kind, data, error, key, time.monotonic() - t0, time.monotonic())
                continue
            if self.stop_event.is_set():
                return None
            if self._health() is not None:
                return None              # dead or stopped mid-job: the watchdog takes over
            if hung(proc.pid, t0, cpu0, HANG_S["fast" if self.kinds is not None else "slow"]):
                self._kill()             # alive but not answering: hung
                return None
            with self.owner._lock:
                stale = system is not None and self.owner._machines[system].serial != serial
            if stale and job_cpu_s(proc.pid, t0, cpu0) > STALE_KILL_S:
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
        r, _, _ = select.select([self._proc.stdout], [], [], SPAWN_TIMEOUT_S)
        if not r:
            self._kill()
            raise RuntimeError(f"no answer within {SPAWN_TIMEOUT_S:g} s")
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
