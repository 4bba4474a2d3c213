"""The dashboard's *report* button: ``maglev report``'s HTML for the machine shown, made in the
analysis child (:meth:`app.analysis_worker.AnalysisWorker.report`, the slow lane's process) and
sent to the asking tab as a download, like the CSV export (app/export.py).

The sim thread only hands over a copy of the values (:meth:`ReportExporter.request`); this
module's one worker thread waits for the child, rewrites the asking tab's progress note with
each stage the child reports, and sends the file. One report at a time; one per
:data:`MIN_INTERVAL_S` per remote address (the CSV export's key, so a reconnecting tab does not
reset it). The HTML is ≈ 0.2 MB (three PNG figures), so nothing larger is held.
"""

from __future__ import annotations

import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any

from . import viser_private

MIN_INTERVAL_S = 5.0


class ReportProgress:
    """The asking tab's note: the stage the child is at and the seconds so far, then "sent"."""

    def __init__(self, client: Any, about: str):
        self.about = about
        self.t0 = time.monotonic()
        self.note = client.add_notification("preparing the standards report…", f"{about}: starting",
                                            loading=True, with_close_button=False)

    def __call__(self, stage: str) -> None:
        self.note.body = f"{self.about}: {stage} ({time.monotonic() - self.t0:.1f} s)"

    def done(self, size: int) -> None:
        self.note.title, self.note.loading = "standards report sent to the browser", False
        self.note.body = f"{self.about}: {size / 1e3:.0f} kB in {time.monotonic() - self.t0:.1f} s"
        self.note.with_close_button, self.note.auto_close_seconds = True, 8.0

    def failed(self, why: str) -> None:
        self.note.title, self.note.loading, self.note.color = "standards report not made", False, "yellow"
        self.note.body = why
        self.note.with_close_button, self.note.auto_close_seconds = True, 10.0


class ReportExporter:
    def __init__(self, server: Any, analysis: Any, min_interval_s: float = MIN_INTERVAL_S):
        self.server, self.analysis = server, analysis
        self.min_interval_s = min_interval_s
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="maglev-report")
        self._lock = threading.Lock()
        self._last: dict[Any, float] = {}
        self._running: Future | None = None
        self.last_report: tuple[str, bytes] | None = None
        self.stages: list[str] = []          # the last report's stages, as the child reported them
        self.reports = 0
        self.refused = 0

    def key(self, client: Any) -> Any:
        cid = getattr(client, "client_id", None)
        if cid is None:
            return None
        host = viser_private.remote_host(self.server, cid)
        return ("address", host) if host is not None else ("client", cid)

    def request(self, client: Any, system: str, values: dict, preset: str, overrides: dict) -> str | None:
        """Queue a report of ``values`` (a copy) for ``client`` (None: every tab); why not, or None."""
        key = self.key(client)
        now = time.monotonic()
        with self._lock:
            if self._running is not None and not self._running.done():
                self.refused += 1
                return "a report is being made; try again when it has arrived"
            last = self._last.get(key)
            if last is not None and now - last < self.min_interval_s:
                self.refused += 1
                return (f"one report every {self.min_interval_s:g} s from this browser; "
                        f"try again in {self.min_interval_s - (now - last):.0f} s")
            self._last[key] = now
            self._running = self._pool.submit(self._work, client, system, dict(values), preset, dict(overrides))
        return None

    def _work(self, client: Any, system: str, values: dict, preset: str, overrides: dict) -> None:
        filename = f"{preset}_standards_report.html"
        progress = ReportProgress(client, filename) if client is not None else None
        stages: list[str] = []

        def stage(text: str) -> None:
            stages.append(text)
            if progress is not None:
                progress(text)

        html, why = self.analysis.report(system, values, preset, overrides, progress=stage)
        self.stages = stages
        if html is None:
            if progress is not None:
                progress.failed(why or "unknown error")
            return
        self.last_report = (filename, html)
        self.reports += 1
        (client if client is not None else self.server).send_file_download(filename, html, save_immediately=True)
        if progress is not None:
            progress.done(len(html))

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
