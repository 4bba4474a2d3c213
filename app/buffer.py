"""Recorded traces: a fixed-size ring buffer of the latest samples, and CSV export."""

from __future__ import annotations

import io
import threading

import numpy as np

from maglev_core.simulator import Traces


class TraceBuffer:
    """The last ``capacity`` samples of every channel. Appended by the sim thread only;
    :meth:`latest` and :meth:`to_csv` may be called from any thread (they copy under a lock)."""

    def __init__(self, capacity: int):
        self.capacity = int(capacity)
        self._data: dict[str, np.ndarray] = {}
        self._n = 0            # total samples appended since clear()
        self._lock = threading.Lock()

    def clear(self) -> None:
        with self._lock:
            self._data = {}
            self._n = 0

    def __len__(self) -> int:
        return min(self._n, self.capacity)

    @property
    def keys(self) -> list[str]:
        return list(self._data)

    def append(self, traces: Traces) -> None:
        if not traces:
            return
        n = len(next(iter(traces.values())))
        if n == 0:
            return
        with self._lock:
            if not self._data or set(self._data) != set(traces):
                self._data = {k: np.zeros(self.capacity) for k in traces}
                self._n = 0
            for k, v in traces.items():
                self._write(self._data[k], np.asarray(v, dtype=np.float64))
            self._n += n

    def _write(self, ring: np.ndarray, v: np.ndarray) -> None:
        cap = self.capacity
        if len(v) >= cap:
            ring[:] = np.roll(v[-cap:], (self._n + len(v)) % cap)
            return
        i = self._n % cap
        first = min(len(v), cap - i)
        ring[i:i + first] = v[:first]
        if first < len(v):
            ring[:len(v) - first] = v[first:]

    def latest(self, n: int | None = None) -> Traces:
        """The last ``n`` samples (default: everything held), oldest first, as copies."""
        with self._lock:
            held = min(self._n, self.capacity)
            n = held if n is None else max(0, min(int(n), held))
            if n == 0:
                return {k: np.zeros(0) for k in self._data}
            end = self._n % self.capacity
            idx = (np.arange(end - n, end)) % self.capacity
            return {k: ring[idx] for k, ring in self._data.items()}

    def ending(self, back: int, n: int) -> Traces:
        """``n`` samples ending ``back`` samples before the newest (``back`` = 0: :meth:`latest`),
        oldest first, as copies of those samples only (the timeline's moments, app/timeline.py)."""
        with self._lock:
            held = min(self._n, self.capacity)
            back = max(0, min(int(back), held))
            n = max(0, min(int(n), held - back))
            end = (self._n - back) % self.capacity
            idx = np.arange(end - n, end) % self.capacity
            return {k: ring[idx] for k, ring in self._data.items()}

    def to_csv(self) -> bytes:
        """Everything held, as CSV with a header of channel names (units in the names)."""
        return traces_csv(self.latest())


def traces_csv(traces: Traces) -> bytes:
    """Traces as CSV with a header of channel names (units in the names)."""
    names = list(traces)
    out = io.StringIO()
    out.write(",".join(names) + "\n")
    if names:
        np.savetxt(out, np.column_stack([traces[k] for k in names]), delimiter=",", fmt="%.9g")
    return out.getvalue().encode("utf-8")
