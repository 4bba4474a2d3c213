"""Shared timing helpers of the benchmark scripts (imported as ``_timing`` from beside them)."""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import time


def start_time(system: str, preset: str, cache_dir: str | None = None) -> float:
    """Seconds from import to the first advanced samples, in a fresh process.

    With ``cache_dir`` numba caches there (an empty folder = a cold start that compiles);
    without it, the cache beside the sources is used (a warm start that loads).
    """
    code = ("import time; t=time.perf_counter(); from maglev_core.presets import load_preset; "
            f"from maglev_core.{system} import Simulator; s=Simulator(load_preset({preset!r}).values); "
            "s.advance(10); print(time.perf_counter()-t)")
    env = dict(os.environ)
    if cache_dir:
        env["NUMBA_CACHE_DIR"] = cache_dir
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.strip())


def timings(fn, repeat: int) -> tuple[float, float]:
    """(best, median) wall time of ``repeat`` calls of ``fn``."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times), statistics.median(times)


def pin_to_one_core() -> None:
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
