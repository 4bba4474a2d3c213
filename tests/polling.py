"""Waiting in tests: poll a condition until it holds, with a generous ceiling (CI shares its
cores with other work; only a condition that never holds fails)."""

from __future__ import annotations

import time

CEILING_S = 120.0


def wait_until(cond, timeout: float = CEILING_S, dt: float = 0.02) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(dt)
    return cond()
