"""The batch engine: many scenario runs in one process, the report of each flattened to paths.

A point is exactly ``maglev simulate``: ``system.run_scenario(values, duration_s)`` with the
preset's values, ``--set`` overrides and the point's own values, and its report flattened to
the JSON paths the CLI prints (``metrics.after.pp_current_A``). Nothing is re-implemented, so
a sweep point equals the single run bit for bit (tests/test_sweep.py). What a sweep saves is
everything around the kernel: one process imports the models once, the numba kernel is
compiled (or loaded from its cache) once per process, and a batch of points runs back to
back; each run costs its coefficient build, its kernel time and its metrics, nothing else.
"""

from __future__ import annotations

import math
import os
from typing import Any, Callable, Mapping, Sequence

#: environment for worker processes: one numba thread, one BLAS thread. On this shared
#: 2-core machine a multi-threaded BLAS call on a 3×3 matrix (scipy's ZOH in the coefficient
#: build) takes ~16 ms instead of ~0.05 ms because its threads fight over the cores.
WORKER_ENV = {
    "NUMBA_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
}


def flatten(report: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested report -> ``{"metrics.after.pp_current_A": 0.028, "stable": True, ...}``.

    Values are plain Python (bool, int, float, str); NumPy scalars are converted."""
    out: dict[str, Any] = {}
    for key, value in report.items():
        path = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, path + "."))
        else:
            if hasattr(value, "item"):
                value = value.item()
            out[path] = value
    return out


def run_point(system_name: str, values: Mapping[str, Any], duration_s: float | None = None) -> dict[str, Any]:
    """One scenario run, as ``maglev simulate`` does it; the flattened report."""
    from ..systems import get_system

    _, report = get_system(system_name).run_scenario(dict(values), duration_s)
    return flatten(report)


def run_batch(system_name: str, base: Mapping[str, Any], settings: Sequence[Mapping[str, Any]],
              duration_s: float | None = None) -> list[dict[str, Any]]:
    """Run ``base`` updated by each setting in turn; the flattened reports in order."""
    return [run_point(system_name, {**base, **s}, duration_s) for s in settings]


def map_batch(system_name: str, base: Mapping[str, Any], settings: Sequence[Mapping[str, Any]],
              duration_s: float | None = None) -> list[dict[str, Any]]:
    """The linear-analysis counterpart of :func:`run_batch` (stability margin per setting)."""
    from .stability import margins

    return [{"linear.margin": m, "linear.stable": bool(m < 0.0)}
            for m in margins(system_name, base, settings)]


def worker_setup(system_name: str | None = None, values: Mapping[str, Any] | None = None,
                 duration_s: float | None = None) -> None:
    """Run once in each worker process before its first batch: threads, signals, and (given a
    point) one warm-up run that loads the compiled kernel and the models' imports."""
    import signal

    for k, v in WORKER_ENV.items():
        os.environ.setdefault(k, v)
    try:  # Ctrl-C goes to the whole process group; the parent decides what to keep
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:  # not the main thread (a Dask worker thread): nothing to do
        pass
    try:
        import numba

        numba.set_num_threads(1)
    except Exception:  # noqa: BLE001 - numba's thread layer may refuse after its first use
        pass
    # a forked worker has its parent's BLAS already loaded: the environment no longer counts
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1)
    if system_name is not None:
        warm_up(system_name, values, duration_s)


def warm_up(system_name: str, values: Mapping[str, Any], duration_s: float | None = None) -> dict[str, Any]:
    """Compile (or load from numba's cache) the kernels by running one short point.

    Called in the parent before any worker starts, so that the on-disk cache is written
    once and the workers only load it (no concurrent first compile into one cache dir)."""
    short = dict(values)
    return run_point(system_name, short, duration_s)


def batches(n: int, workers: int, target: int | None = None) -> list[range]:
    """Split ``range(n)`` into consecutive batches: about 16 per worker, 1 … 64 points each."""
    size = target or max(1, min(64, math.ceil(n / (16 * max(1, workers)))))
    return [range(i, min(n, i + size)) for i in range(0, n, size)]


BatchFn = Callable[..., list]
