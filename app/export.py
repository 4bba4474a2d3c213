"""CSV export off the simulation thread, rate-limited per client address, bounded in memory.

Formatting the recorded traces as CSV (10.9 MB for 5 s of every channel at 20 kHz) took
3.0–3.4 s and ran on the sim thread, which dropped to 0.80× real time while any client could
repeat it. Now the sim thread only takes a snapshot of the buffer (copies, under the buffer's
lock: milliseconds) and hands it to :class:`CsvExporter`'s one worker thread, which formats
and sends it, with a note in the asking tab saying how far it is (:class:`Progress`). One
export runs at a time; a refused request gets a message in that tab.

Limits that a reconnecting tab does not reset (issue 20: a client that never read took RSS
600 → 717 MB in 55 s, and reconnecting reset a per-tab limit): they are kept per *remote
address* (every tab of one browser, and every reconnection, shares it), not per connection:

* one export every :data:`MIN_INTERVAL_S` per address;
* an export is *in flight* until its client is gone or reads again (its connection is
  flowing, :func:`app.slow_clients.flowing`, :data:`TAKEN_AFTER_S` after the export was sent):
  while a client does not read, viser's sender holds the export's frame (22 MB for 11 MB of
  CSV) until the connection ends. While one is in flight the same address gets no other, and
  all in flight together stay under :data:`MAX_IN_FLIGHT_BYTES`; :mod:`app.slow_clients` ends
  a connection that has not read for 30 s. So a browser that never reads holds at most one
  export in this process at a time, and all of them together at most that bound plus one.
"""

from __future__ import annotations

import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

import io

import numpy as np

from . import slow_clients, viser_private

MIN_INTERVAL_S = 5.0
#: bytes of exports queued to clients and not yet taken by them, over all clients
MAX_IN_FLIGHT_BYTES = 48_000_000
#: an export counts as taken once its connection reads again this long after it was sent
TAKEN_AFTER_S = 3.0
#: formatting holds the GIL; in slices of this many rows with a short pause between them,
#: the sim thread (which needs the GIL between its numba steps) never waits long for it
CHUNK_ROWS = 500
PAUSE_S = 0.002


#: the tab's progress note is rewritten every this many seconds while a CSV is formatted
PROGRESS_S = 0.5


def traces_csv(traces: dict, chunk_rows: int = CHUNK_ROWS, pause_s: float = PAUSE_S,
               progress: Any = None) -> bytes:
    """The same CSV as :meth:`app.buffer.TraceBuffer.to_csv`, formatted in slices;
    ``progress(fraction)`` is called after each slice, if given."""
    names = list(traces)
    out = io.StringIO()
    out.write(",".join(names) + "\n")
    if names:
        table = np.column_stack([traces[k] for k in names])
        for i in range(0, len(table), chunk_rows):
            np.savetxt(out, table[i:i + chunk_rows], delimiter=",", fmt="%.9g")
            if progress is not None:
                progress(min(1.0, (i + chunk_rows) / len(table)))
            time.sleep(pause_s)
    return out.getvalue().encode("utf-8")


class Progress:
    """The asking tab's note while its CSV is formatted: what is being written, how far (a 10.8 MB
    export took 5.5 s with nothing shown), then "sent" (issue 22)."""

    def __init__(self, client: Any, filename: str, traces: dict, what: str = "CSV", about: str | None = None):
        n = len(next(iter(traces.values()), ())) if about is None else 0
        self.about = f"{filename}: {n:,} samples × {len(traces)} channels" if about is None else f"{filename}: {about}"
        self.what = what
        self._t = 0.0
        self.note = client.add_notification(f"preparing the {what}…", f"{self.about} — {0:.0%}", loading=True,
                                            with_close_button=False)

    def __call__(self, fraction: float) -> None:
        now = time.monotonic()
        if now - self._t >= PROGRESS_S:
            self._t = now
            self.note.body = f"{self.about} — {fraction:.0%}"

    def done(self, size: int) -> None:
        self.note.title, self.note.loading = f"{self.what} sent to the browser", False
        self.note.body = f"{self.about}, {size / 1e6:.1f} MB"
        self.note.with_close_button, self.note.auto_close_seconds = True, 6.0


class CsvExporter:
    def __init__(self, server: Any, min_interval_s: float = MIN_INTERVAL_S,
                 max_in_flight_bytes: int = MAX_IN_FLIGHT_BYTES):
        self.server = server
        self.min_interval_s = min_interval_s
        self.max_in_flight_bytes = max_in_flight_bytes
        #: exports sent and not yet taken: (client id, address key, bytes, when sent)
        self._in_flight: list[tuple[Any, Any, int, float]] = []
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="maglev-export")
        self._lock = threading.Lock()
        self._last: dict[Any, float] = {}
        self._running: Future | None = None
        self.last_export: tuple[str, bytes] | None = None
        self.exports = 0
        self.refused = 0

    def request(self, client: Any, filename: str, traces: dict, header: str = "") -> str | None:
        """Queue one export of ``traces`` (a snapshot) for ``client`` (None: every tab).
        Returns why it is refused, or None."""
        key = self.key(client)
        now = time.monotonic()
        with self._lock:
            if self._running is not None and not self._running.done():
                self.refused += 1
                return "an export is being prepared; try again in a moment"
            last = self._last.get(key)
            if last is not None and now - last < self.min_interval_s:
                self.refused += 1
                return (f"one export every {self.min_interval_s:g} s from this browser; "
                        f"try again in {self.min_interval_s - (now - last):.0f} s")
            why = self._in_flight_refusal(key)
            if why is not None:
                self.refused += 1
                return why
            self._last[key] = now
            self._running = self._pool.submit(self._work, client, filename, traces, header)
        return None

    def key(self, client: Any) -> Any:
        """What the limits are kept by: the client's remote address (a reconnection keeps it);
        its connection id only when the address is unknown; None for "every tab"."""
        cid = getattr(client, "client_id", None)
        if cid is None:
            return None
        host = viser_private.remote_host(self.server, cid)
        return ("address", host) if host is not None else ("client", cid)

    def in_flight_bytes(self) -> int:
        """Bytes of sent exports their clients have not taken yet (forgetting the taken ones)."""
        with self._lock:
            self._in_flight_refusal(object())
            return sum(n for _, _, n, _ in self._in_flight)

    def _in_flight_refusal(self, key: Any) -> str | None:
        """(lock held) Why ``key`` may not start an export now, given what is still in flight."""
        now = time.monotonic()
        still = []
        for cid, k, n, sent in self._in_flight:
            state = slow_clients.flowing(self.server, cid)
            if state is None or (state and now - sent >= TAKEN_AFTER_S):
                continue       # gone, or reading again well after it was sent: taken
            still.append((cid, k, n, sent))
        self._in_flight = still
        if any(k == key for _, k, _, _ in still):
            return "the last export to this browser is still being sent; try again when it has arrived"
        if sum(n for _, _, n, _ in still) >= self.max_in_flight_bytes:
            return "other exports are still being sent; try again in a moment"
        return None

    def content(self, client: Any, filename: str, traces: dict, header: str) -> tuple[bytes, Progress | None]:
        """(worker thread) The file's bytes, and the asking tab's progress note (None: no tab)."""
        progress = Progress(client, filename, traces) if client is not None else None
        return header.encode("utf-8") + traces_csv(traces, progress=progress), progress   # header: the setup (setup_file.py)

    def _work(self, client: Any, filename: str, traces: dict, header: str = "") -> None:
        content, progress = self.content(client, filename, traces, header)
        self.last_export = (filename, content)
        self.exports += 1
        target = client if client is not None else self.server
        cid = getattr(client, "client_id", None)
        with self._lock:
            self._in_flight.append((cid, self.key(client), len(content), time.monotonic()))
        target.send_file_download(filename, content, save_immediately=True)
        if progress is not None:
            progress.done(len(content))

    def wait_idle(self, timeout: float) -> bool:
        with self._lock:
            fut = self._running
        if fut is None:
            return True
        try:
            fut.result(timeout)
        except TimeoutError:
            return False
        return True

    def stop(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
