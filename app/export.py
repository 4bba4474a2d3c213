"""CSV export off the simulation thread, rate-limited per client.

Formatting the recorded traces as CSV (10.9 MB for 5 s of every channel at 20 kHz) took
3.0–3.4 s and ran on the sim thread, which dropped to 0.80× real time while any client could
repeat it. Now the sim thread only takes a snapshot of the buffer (copies, under the buffer's
lock: milliseconds) and hands it to :class:`CsvExporter`'s one worker thread, which formats
and sends it, with a note in the asking tab saying how far it is (:class:`Progress`). One
export runs at a time; a client may start one every
:data:`MIN_INTERVAL_S`; a refused request gets a message in that tab.
"""

from __future__ import annotations

import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

import io

import numpy as np

MIN_INTERVAL_S = 5.0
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

    def __init__(self, client: Any, filename: str, traces: dict):
        n = len(next(iter(traces.values()), ()))
        self.about = f"{filename}: {n:,} samples × {len(traces)} channels"
        self._t = 0.0
        self.note = client.add_notification("preparing the CSV…", f"{self.about} — {0:.0%}", loading=True,
                                            with_close_button=False)

    def __call__(self, fraction: float) -> None:
        now = time.monotonic()
        if now - self._t >= PROGRESS_S:
            self._t = now
            self.note.body = f"{self.about} — {fraction:.0%}"

    def done(self, size: int) -> None:
        self.note.title, self.note.loading = "CSV sent to the browser", False
        self.note.body = f"{self.about}, {size / 1e6:.1f} MB"
        self.note.with_close_button, self.note.auto_close_seconds = True, 6.0


class CsvExporter:
    def __init__(self, server: Any, min_interval_s: float = MIN_INTERVAL_S):
        self.server = server
        self.min_interval_s = min_interval_s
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
        key = getattr(client, "client_id", None)
        now = time.monotonic()
        with self._lock:
            if self._running is not None and not self._running.done():
                self.refused += 1
                return "an export is being prepared; try again in a moment"
            last = self._last.get(key)
            if last is not None and now - last < self.min_interval_s:
                self.refused += 1
                return f"one export every {self.min_interval_s:g} s per tab; try again in {self.min_interval_s - (now - last):.0f} s"
            self._last[key] = now
            self._running = self._pool.submit(self._work, client, filename, traces, header)
        return None

    def _work(self, client: Any, filename: str, traces: dict, header: str = "") -> None:
        progress = Progress(client, filename, traces) if client is not None else None
        content = header.encode("utf-8") + traces_csv(traces, progress=progress)   # header: the setup (setup_file.py)
        self.last_export = (filename, content)
        self.exports += 1
        target = client if client is not None else self.server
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
