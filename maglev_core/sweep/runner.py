"""Running a study's points through a backend: batches, progress, journal, Ctrl-C.

``execute`` sends the points that are not done yet in batches, shows a progress bar (rate and
ETA, on stderr, from one second on), appends each finished batch to the journal, and on
Ctrl-C cancels what is queued and returns what finished (``complete = False``).
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Sequence

from .engine import batches


@dataclass
class Outcome:
    rows: list[dict | None]
    complete: bool
    elapsed_s: float
    ran: int = 0
    backend: str = ""
    extra: dict = field(default_factory=dict)


def execute(fn: Callable, backend, system: str, base: Mapping[str, Any], settings: Sequence[Mapping[str, Any]],
            duration_s: float | None, done: Mapping[int, dict] | None = None, journal=None,
            desc: str = "runs", groups: Sequence[Sequence[int]] | None = None) -> Outcome:
    """Run every setting not in ``done``; ``groups`` overrides the batching (lists of indices)."""
    from tqdm import tqdm

    # no tqdm monitor thread: the bar is updated at every batch anyway, and a thread left
    # running would make the next local pool spawn instead of fork (backends._context)
    tqdm.monitor_interval = 0

    n = len(settings)
    done = dict(done or {})
    rows: list[dict | None] = [done.get(i) for i in range(n)]
    todo = [i for i in range(n) if i not in done]
    if groups is None:
        groups = [[todo[j] for j in r] for r in batches(len(todo), getattr(backend, "workers", 1))]
    else:
        groups = [[i for i in g if i not in done] for g in groups]
        groups = [g for g in groups if g]
    t0 = time.perf_counter()
    bar = tqdm(total=n, initial=n - len(todo), desc=desc, unit="run", file=sys.stderr, delay=1.0,
               mininterval=0.5, dynamic_ncols=True, leave=True)
    complete = True
    ran = 0
    try:
        payload = [[settings[i] for i in g] for g in groups]
        for j, result in backend.run(fn, system, base, payload, duration_s):
            idx = groups[j]
            for i, r in zip(idx, result):
                rows[i] = r
            if journal is not None:
                journal.add(idx, result)
            ran += len(idx)
            bar.update(len(idx))
    except KeyboardInterrupt:
        complete = False
        backend.close(cancel=True)
    finally:
        bar.close()
    complete = complete and all(r is not None for r in rows)
    return Outcome(rows, complete, time.perf_counter() - t0, ran, getattr(backend, "description", ""))
