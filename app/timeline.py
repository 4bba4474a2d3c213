"""The timeline of a machine (issue 27): the last :data:`SPAN_S` seconds of every channel, bounded
in memory, and the marks of what happened in them.

* **Full rate** for the newest :data:`~app.sim_thread.RECORD_S` (5 s): that is the run's
  :class:`~app.buffer.TraceBuffer`, every sample of every channel (the plots and the CSV read it
  already), not a second copy.
* **Beyond**, back to :data:`SPAN_S`: per channel the min and the max of each bin of
  ``decimation`` samples (:class:`Envelope`), in rings of a fixed size allocated once, so a
  drawn envelope never hides a peak (as the live plots, app/plots.py).
* **Marks** (:class:`Mark`): touchdown and lift-off (the sample where the contact flag rises
  or falls: exact to one sample), amplifier saturation (the chunk in which the simulator's
  count of saturated samples grew), C_g / RC switch-ons (their ``active`` flags rising), the
  actions triggered (set-point step, push, drop, kick …) and parameter changes (a gain), at the
  simulated time they were applied. At most :data:`MAX_MARKS`; older than the span are dropped.

**Memory bound**: :data:`MAX_BYTES` (100 MB) per machine, whatever the settings: the full-rate
buffer's bytes plus the envelope rings (2 × channels × bins × 8 B, plus the bins' times) plus
the marks (≤ :data:`MAX_MARKS` × :data:`MARK_BYTES`). :func:`plan` picks the smallest
decimation (a whole number of samples, at least :data:`MIN_BIN_S` long) for which that sum stays
under the bound, and refuses a setting that cannot (span too long for any decimation the
plots would still resolve). ``Timeline.nbytes`` is what is allocated; the sim thread is the
only writer (:meth:`Timeline.record`, :meth:`Timeline.mark`); readers copy under the lock.
"""

from __future__ import annotations

import collections
import math
import threading
from dataclasses import dataclass

import numpy as np

#: how far back the timeline reaches, s (a setting: :class:`Timeline` takes ``span_s``)
SPAN_S = 60.0
#: bytes a machine's timeline may hold, whatever the settings (full rate + envelopes + marks)
MAX_BYTES = 100_000_000
#: the finest envelope bin, s (a 30 Hz frame of a 60 s view draws ~2 s per pixel column anyway)
MIN_BIN_S = 1e-3
#: the coarsest bin the envelope may use to fit the bound (beyond it a setting is refused)
MAX_BIN_S = 0.1
#: marks kept, and what one is counted as (a small dataclass and its strings)
MAX_MARKS = 2000
MARK_BYTES = 400

#: the kinds of mark, and how the page names them
KINDS = {"touchdown": "touchdown", "liftoff": "lift-off", "saturation": "amplifier saturated",
         "switch_on": "switched on", "action": "action", "set": "changed"}


class TimelineError(ValueError):
    """A setting whose timeline cannot stay under :data:`MAX_BYTES` (one line, for users)."""


@dataclass(frozen=True)
class Mark:
    t_s: float
    kind: str          # a key of KINDS
    text: str


@dataclass(frozen=True)
class Plan:
    decimation: int    # samples per envelope bin
    bins: int          # bins in the ring
    full_rate_bytes: int
    envelope_bytes: int
    marks_bytes: int

    @property
    def nbytes(self) -> int:
        return self.full_rate_bytes + self.envelope_bytes + self.marks_bytes


def plan(channels: int, dt_s: float, span_s: float = SPAN_S, full_rate_s: float = 5.0,
         max_bytes: int = MAX_BYTES) -> Plan:
    """The envelope's decimation and size for ``channels`` channels at ``dt_s`` over ``span_s``
    (the full-rate part, ``full_rate_s``, is the trace buffer's), within ``max_bytes``."""
    if not (math.isfinite(span_s) and span_s > 0 and math.isfinite(dt_s) and dt_s > 0 and channels > 0):
        raise TimelineError(f"timeline: span {span_s!r} s, dt {dt_s!r} s, {channels} channels is not a timeline")
    full = int(round(full_rate_s / dt_s)) * channels * 8
    marks = MAX_MARKS * MARK_BYTES
    dec = max(1, int(math.ceil(MIN_BIN_S / dt_s - 1e-9)))
    while True:
        bins = int(math.ceil(span_s / (dec * dt_s))) + 1
        env = bins * (2 * channels + 1) * 8          # min and max per channel, and the bin's time
        if full + env + marks <= max_bytes:
            return Plan(dec, bins, full, env, marks)
        if dec * dt_s >= MAX_BIN_S:
            raise TimelineError(f"timeline: {span_s:g} s of {channels} channels does not fit "
                                f"{max_bytes / 1e6:.0f} MB even at {dec * dt_s * 1e3:g} ms bins")
        dec *= 2


class Envelope:
    """Min/max of every ``decimation`` consecutive samples of each channel, in a ring of ``bins``.
    Bin k holds samples k·d … (k+1)·d − 1 counted from :meth:`clear`; an incomplete last bin waits
    for its next samples (``_tail``), so bins never straddle two appends inconsistently."""

    def __init__(self, names: list[str], decimation: int, bins: int):
        self.names, self.d, self.bins = list(names), int(decimation), int(bins)
        self.lo = np.zeros((len(self.names), self.bins))
        self.hi = np.zeros((len(self.names), self.bins))
        self.t0 = np.zeros(self.bins)                      # time of each bin's first sample
        self.count = 0                                     # complete bins written since clear()
        self._tail = np.zeros((len(self.names), 0))

    @property
    def nbytes(self) -> int:
        return self.lo.nbytes + self.hi.nbytes + self.t0.nbytes + self._tail.nbytes

    def clear(self) -> None:
        self.count = 0
        self._tail = np.zeros((len(self.names), 0))

    def append(self, traces: dict) -> None:
        block = np.vstack([np.asarray(traces[n], dtype=np.float64) for n in self.names])
        if self._tail.shape[1]:
            block = np.hstack([self._tail, block])
        nb = block.shape[1] // self.d
        if nb:
            full = block[:, :nb * self.d].reshape(len(self.names), nb, self.d)
            lo, hi = full.min(axis=2), full.max(axis=2)
            t0 = full[self.names.index("t_s"), :, 0]
            if nb > self.bins:                           # more than the ring holds: its newest part
                lo, hi, t0 = lo[:, -self.bins:], hi[:, -self.bins:], t0[-self.bins:]
                self.count += nb - self.bins
                nb = self.bins
            idx = (self.count + np.arange(nb)) % self.bins
            self.lo[:, idx], self.hi[:, idx], self.t0[idx] = lo, hi, t0
            self.count += nb
        self._tail = block[:, nb * self.d:].copy() if block.shape[1] > nb * self.d else block[:, :0].copy()

    def between(self, t_from: float, t_to: float) -> dict:
        """``{"t_s": bin start times, name: (lo, hi)}`` of the bins starting in [t_from, t_to), oldest first."""
        held = min(self.count, self.bins)
        idx = (self.count - held + np.arange(held)) % self.bins
        t = self.t0[idx]
        sel = idx[(t >= t_from) & (t < t_to)]
        out: dict = {"t_s": self.t0[sel].copy()}
        for j, n in enumerate(self.names):
            if n != "t_s":
                out[n] = (self.lo[j, sel].copy(), self.hi[j, sel].copy())
        return out


class Timeline:
    """One machine's timeline: the run's full-rate ``buffer`` (newest 5 s), the envelope back to
    ``span_s``, and the marks. Written by the sim thread only."""

    def __init__(self, buffer, dt_s: float, span_s: float = SPAN_S, max_bytes: int = MAX_BYTES):
        self.buffer, self.dt_s, self.span_s, self.max_bytes = buffer, float(dt_s), float(span_s), int(max_bytes)
        self._lock = threading.Lock()
        self.envelope: Envelope | None = None
        self.plan: Plan | None = None
        self.marks: collections.deque = collections.deque(maxlen=MAX_MARKS)
        self.t_end: float | None = None                 # simulated time of the newest sample recorded
        self._prev_contact: bool | None = None
        self._prev_status: dict = {}

    @property
    def nbytes(self) -> int:
        """Bytes held: the full-rate buffer's rings, the envelope's, the marks' (counted at MARK_BYTES)."""
        buf = sum(r.nbytes for r in getattr(self.buffer, "_data", {}).values())
        env = self.envelope.nbytes if self.envelope is not None else 0
        return buf + env + len(self.marks) * MARK_BYTES

    def clear(self) -> None:
        """A reset: the recording starts again (the buffer is cleared by the run)."""
        with self._lock:
            if self.envelope is not None:
                self.envelope.clear()
            self.marks.clear()
            self.t_end = None
            self._prev_contact = None
            self._prev_status = {}

    def record(self, traces: dict, status: dict | None = None) -> None:
        """Sim thread, after every advance (the same chunk the buffer got): the envelope, and the
        marks the chunk and the simulator's ``status`` show."""
        if not traces or len(traces.get("t_s", ())) == 0:
            return
        from .view_base import contact_samples

        with self._lock:
            if self.envelope is None or set(self.envelope.names) != set(traces):
                names = ["t_s"] + [k for k in traces if k != "t_s"]
                self.plan = plan(len(names), self.dt_s, self.span_s, self.buffer.capacity * self.dt_s,
                                 self.max_bytes)
                self.envelope = Envelope(names, self.plan.decimation, self.plan.bins)
            self.envelope.append(traces)
            t = np.asarray(traces["t_s"])
            c = contact_samples(traces)
            if c.size:
                prev = self._prev_contact if self._prev_contact is not None else False
                edges = np.flatnonzero(np.diff(np.concatenate([[prev], c]).astype(np.int8)))
                for k in edges:
                    self._mark(float(t[k]), "touchdown" if c[k] else "liftoff",
                               "touchdown" if c[k] else "lift-off")
                self._prev_contact = bool(c[-1])
            if status is not None:
                self._status_marks(float(t[-1]), status)
            self.t_end = float(t[-1])
            self._forget(self.t_end - self.span_s)

    def _status_marks(self, t: float, status: dict) -> None:
        prev = self._prev_status
        n = status.get("saturated_samples")
        if n is not None and prev.get("saturated_samples") is not None and n > prev["saturated_samples"]:
            if not prev.get("_saturating"):
                self._mark(t, "saturation", "amplifier at its current limit")
            status = {**status, "_saturating": True}
        else:
            status = {**status, "_saturating": False}
        for key, label in (("cg_active", "C_g"), ("rc_active", "RC")):
            if status.get(key) and prev and not prev.get(key):
                self._mark(t, "switch_on", f"{label} on")
        self._prev_status = status

    def mark(self, kind: str, text: str, t_s: float | None = None) -> None:
        """Sim thread: a mark at ``t_s`` (default: the newest sample's time), e.g. an action."""
        with self._lock:
            t = self.t_end if t_s is None else float(t_s)
            if t is not None:
                self._mark(t, kind, text)

    def _mark(self, t: float, kind: str, text: str) -> None:
        assert kind in KINDS, kind
        self.marks.append(Mark(t, kind, text[:120]))

    def _forget(self, t_from: float) -> None:
        while self.marks and self.marks[0].t_s < t_from:
            self.marks.popleft()

    # -- any thread (copies) ----------------------------------------------------------------
    def span(self) -> tuple[float, float] | None:
        """(oldest, newest) simulated time the timeline holds, or None when empty (no copy of
        the buffer: its oldest sample is ``len − 1`` samples before the newest)."""
        with self._lock:
            if self.t_end is None:
                return None
            oldest = self.t_end - (len(self.buffer) - 1) * self.dt_s
            env = self.envelope
            if env is not None and env.count:
                oldest = min(oldest, float(env.t0[(env.count - min(env.count, env.bins)) % env.bins]))
            return oldest, self.t_end

    def _back(self, t_s: float) -> int | None:
        """How many samples before the newest the sample at ``t_s`` is (None: not in the buffer)."""
        if self.t_end is None:
            return None
        back = int(round((self.t_end - t_s) / self.dt_s))
        return back if 0 <= back < len(self.buffer) else None

    def last_mark(self, kind: str, before: float | None = None) -> Mark | None:
        with self._lock:
            for m in reversed(self.marks):
                if m.kind == kind and (before is None or m.t_s <= before):
                    return m
        return None

    def marks_between(self, t_from: float, t_to: float) -> list[Mark]:
        with self._lock:
            return [m for m in self.marks if t_from <= m.t_s <= t_to]

    def window(self, t_end: float, seconds: float) -> tuple[dict, bool]:
        """The channels over ``(t_end − seconds, t_end]``: every sample when that lies in the
        full-rate buffer (``(traces, True)``; only those samples are copied), else the
        envelope's bins, each as two samples (its min then its max, at the bin's start time:
        ``(traces, False)``)."""
        n = max(1, int(round(seconds / self.dt_s)))
        back = self._back(t_end)
        if back is not None and back + n <= len(self.buffer):
            return self.buffer.ending(back, n), True
        with self._lock:
            env = self.envelope.between(t_end - seconds, t_end) if self.envelope is not None else {"t_s": np.zeros(0)}
        out = {"t_s": np.repeat(env["t_s"], 2)}
        for k, v in env.items():
            if k != "t_s":
                lo, hi = v
                out[k] = np.column_stack([lo, hi]).ravel()
        return out, False

    def at(self, t_s: float) -> dict:
        """Every channel at the sample nearest ``t_s`` (full rate), or the envelope bin's middle
        (the mean of its min and max) beyond the full-rate part: ``{name: value, "exact": bool}``."""
        back = self._back(t_s)
        if back is not None:
            w = self.buffer.ending(back, 1)
            return {**{k: float(v[0]) for k, v in w.items()}, "exact": True}
        with self._lock:
            if self.envelope is None or self.envelope.count == 0:
                return {"exact": False}
            d = self.envelope.d * self.dt_s
            env = self.envelope.between(t_s - d, t_s + 1e-12)
        if env["t_s"].size == 0:
            return {"exact": False}
        out = {"t_s": float(env["t_s"][-1]), "exact": False}
        for k, v in env.items():
            if k != "t_s":
                out[k] = 0.5 * float(v[0][-1] + v[1][-1])
        return out
