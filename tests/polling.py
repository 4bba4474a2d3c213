"""Waiting in tests: poll a condition until it holds, with a generous ceiling (CI shares its
cores with other work; only a condition that never holds fails)."""

from __future__ import annotations

import time

#: seconds. The analysis child runs at nice 5 (app/stability.py): at load 20 on 2 cores the
#: rotor's Campbell job (2.6 s of CPU) took 99 s of wall time, at load 28 it would take ~115 s
CEILING_S = 300.0


def wait_until(cond, timeout: float = CEILING_S, dt: float = 0.02) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(dt)
    return cond()
