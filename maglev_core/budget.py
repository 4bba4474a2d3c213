"""Memory estimate of a headless run, checked before it starts.

A run keeps every channel of every sample in memory (float64 traces), plus the simulator's
working copies while the traces are assembled: measured peak resident memory grows by about
2.4 × 8 bytes per channel per sample (``/usr/bin/time -v maglev simulate xu2017 --duration
2`` vs ``--duration 8``: +20 MB for 120 000 more samples of 9 channels), on top of ~250 MB
for the interpreter, NumPy and the compiled kernels. ``--duration 600`` at 20 kHz is then
≈ 2.3 GB, and at 50 kHz ≈ 5.4 GB (the review measured 2.1 and 5.0 GB).

The ceiling is ``--max-memory GB`` or the environment variable ``MAGLEV_MAX_MEMORY_GB``
(default :data:`DEFAULT_CEILING_GB`, well below a 24 GiB machine).
"""

from __future__ import annotations

import os
from typing import Any, Mapping

from .numbers import NumberError, parse_number

DEFAULT_CEILING_GB = 4.0
BASE_BYTES = 250e6
BYTES_PER_CHANNEL_SAMPLE = 8 * 2.5   # float64, with the measured 2.4× working copies (rounded up)


class BudgetError(ValueError):
    """A run would need more memory than the ceiling (one line, for users)."""


def ceiling_gb(flag: float | None = None) -> float:
    if flag is not None:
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


def estimate_bytes(system: Any, values: Mapping[str, Any], duration_s: float | None = None) -> float:
    """Peak memory of ``run_scenario(values, duration_s)``, from the sample count."""
    duration = float(duration_s if duration_s is not None else values["duration_s"])
    samples = duration * float(values["sample_rate_hz"])
    channels = len(system.Simulator.channels) + 1   # + the time axis
    return BASE_BYTES + samples * channels * BYTES_PER_CHANNEL_SAMPLE


def check(system: Any, values: Mapping[str, Any], duration_s: float | None = None,
          ceiling: float | None = None) -> float:
    """Raise :class:`BudgetError` if the run's estimate exceeds the ceiling (GB); return the estimate."""
    need = estimate_bytes(system, values, duration_s)
    limit = ceiling_gb(ceiling)
    if need > limit * 1e9:
        raise BudgetError(
            f"this run needs about {need / 1e9:.1f} GB of memory (ceiling {limit:g} GB): use a shorter "
            "--duration or a lower sample_rate_hz, or raise the ceiling with --max-memory GB")
    return need
