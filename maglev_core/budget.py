"""Memory estimate of every command that runs simulations, checked before it starts.

A run keeps every channel of every sample in memory (float64 traces), plus the simulator's
working copies while the traces are assembled: measured peak resident memory grows by about
2.4 × 8 bytes per channel per sample (``/usr/bin/time -v maglev simulate xu2017 --duration
2`` vs ``--duration 8``: +20 MB for 120 000 more samples of 9 channels), on top of ~250 MB
for the interpreter, NumPy and the compiled kernels. ``--duration 600`` at 20 kHz is then
≈ 2.3 GB, and at 50 kHz ≈ 5.4 GB (the review measured 2.1 and 5.0 GB).

A study (``sweep``, ``montecarlo``, ``analyze --map``) has a parent process (which runs the
warm-up point) and N local workers, each running one point at a time. A forked worker shares
the parent's imports: its own memory is ~20 MB plus the point's traces (measured: private
memory of each of 2 workers, ``/proc/PID/smaps_rollup``, 18 MB with ``--duration 2`` and 73 MB
with ``--duration 20``; the traces' estimate is 8 and 80 MB). So :func:`check_study` refuses a
study whose largest point alone exceeds the ceiling (*per worker*) and one whose parent plus
N workers exceed it (*in total*), and gives the number of workers that fits. A spawned
worker (no fork on the platform, or a parent with threads) imports everything again: it is
counted as a whole process (:data:`BASE_BYTES`).

The ceiling is ``--max-memory GB`` or the environment variable ``MAGLEV_MAX_MEMORY_GB``
(default :data:`DEFAULT_CEILING_GB`, well below a 24 GiB machine); it must be positive.
"""

from __future__ import annotations

import os
from typing import Any, Mapping, Sequence

from .numbers import NumberError, parse_number

DEFAULT_CEILING_GB = 4.0
BASE_BYTES = 250e6
BYTES_PER_CHANNEL_SAMPLE = 8 * 2.5   # float64, with the measured 2.4× working copies (rounded up)
#: a forked worker's own memory besides its point's traces (measured 18 MB, rounded up)
FORKED_WORKER_BYTES = 25e6


class BudgetError(ValueError):
    """A run would need more memory than the ceiling (one line, for users)."""


def add_argument(parser) -> None:
    """``--max-memory GB`` on a subcommand that runs simulations (one definition for all)."""
    from .numbers import number_arg

    parser.add_argument("--max-memory", type=number_arg, default=None, metavar="GB",
                        help=f"refuse runs estimated to need more (default {DEFAULT_CEILING_GB:g} GB "
                             "or $MAGLEV_MAX_MEMORY_GB)")


def ceiling_gb(flag: float | None = None) -> float:
    if flag is not None:
        if not flag > 0:
            raise BudgetError(f"--max-memory must be a positive number of GB, got {flag:g}")
        return float(flag)
    env = os.environ.get("MAGLEV_MAX_MEMORY_GB")
    if env is None:
        return DEFAULT_CEILING_GB
    try:
        value = parse_number(env)
    except NumberError as exc:
        raise BudgetError(f"MAGLEV_MAX_MEMORY_GB: {exc}") from None
    if value <= 0:
        raise BudgetError(f"MAGLEV_MAX_MEMORY_GB must be positive, got {env}")
    return value


def traces_bytes(system: Any, values: Mapping[str, Any], duration_s: float | None = None) -> float:
    """Memory of the traces (and their working copies) of ``run_scenario(values, duration_s)``."""
    duration = float(duration_s if duration_s is not None else values["duration_s"])
    samples = duration * float(values["sample_rate_hz"])
    channels = len(system.Simulator.channels) + 1   # + the time axis
    return samples * channels * BYTES_PER_CHANNEL_SAMPLE


def estimate_bytes(system: Any, values: Mapping[str, Any], duration_s: float | None = None) -> float:
    """Peak memory of ``run_scenario(values, duration_s)`` in a process of its own."""
    return BASE_BYTES + traces_bytes(system, values, duration_s)


def largest_point_bytes(system: Any, values: Mapping[str, Any], settings: Sequence[Mapping[str, Any]],
                        duration_s: float | None = None) -> float:
    """The traces' memory of a study's largest point (a grid may vary the duration or the rate)."""
    keys = ("duration_s", "sample_rate_hz")
    if not any(k in s for s in settings[:1] for k in keys):
        return traces_bytes(system, values, duration_s)
    return max(traces_bytes(system, {**values, **{k: s[k] for k in keys if k in s}}, duration_s) for s in settings)


def check(system: Any, values: Mapping[str, Any], duration_s: float | None = None,
          ceiling: float | None = None) -> float:
    """Raise :class:`BudgetError` if the run's estimate exceeds the ceiling (GB); return the estimate."""
    need = estimate_bytes(system, values, duration_s)
    limit = ceiling_gb(ceiling)
    if need > limit * 1e9:
        raise BudgetError(
            f"this run needs about {gb(need)} of memory (ceiling {limit:g} GB): use a shorter "
            "--duration or a lower sample_rate_hz, or raise the ceiling with --max-memory GB")
    return need


def study_bytes(point_bytes: float, workers: int, worker_bytes: float = FORKED_WORKER_BYTES) -> float:
    """A study's total: the parent (with its warm-up point) and ``workers`` workers, one point each."""
    return BASE_BYTES + point_bytes + workers * (worker_bytes + point_bytes)


def check_study(point_bytes: float, workers: int, ceiling: float | None = None, fewer_ok: bool = False,
                worker_bytes: float = FORKED_WORKER_BYTES) -> int:
    """The number of workers a study runs on within the ceiling: ``workers``, or (``fewer_ok``:
    the count was a default, not asked for) as many as fit. :class:`BudgetError` if one point
    alone does not fit, or if ``workers`` were asked for and do not fit. ``workers = 0``: the
    points run elsewhere (a Dask cluster), only the parent and the point are checked."""
    limit = ceiling_gb(ceiling)
    one = BASE_BYTES + point_bytes
    if one > limit * 1e9:
        raise BudgetError(
            f"each point of this study needs about {gb(one)} of memory per worker (ceiling {limit:g} GB): "
            "use a shorter --duration or a lower sample_rate_hz, or raise the ceiling with --max-memory GB")
    fit = int((limit * 1e9 - one) // (worker_bytes + point_bytes))
    if workers <= fit:
        return workers
    if fewer_ok and fit >= 1:
        return fit
    if fewer_ok:                 # not even one fits: say what one needs
        workers = 1
    need = study_bytes(point_bytes, workers, worker_bytes)
    hint = f"use --workers {fit} or fewer, or raise" if fit >= 1 else "raise"
    raise BudgetError(f"{workers} worker{'s' if workers > 1 else ''} and the parent process need about {gb(need)} "
                      f"of memory in total (ceiling {limit:g} GB): {hint} the ceiling with --max-memory GB")


def gb(n_bytes: float) -> str:
    """Bytes as GB for a message, 3 significant digits (0.258 GB against a 0.255 GB ceiling)."""
    return f"{n_bytes / 1e9:.3g} GB"
