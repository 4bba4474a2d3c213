"""Running a simulator by hand in tests: :func:`run` it for some simulated seconds, or
:func:`after_setting` a value (a bad gain that touches down, a switch) for a while."""

from __future__ import annotations

from typing import Any


def run(sim: Any, seconds: float) -> dict:
    """The traces of the next ``seconds`` of simulated time."""
    return sim.advance(int(round(seconds / sim.dt_s)))


def after_setting(sim: Any, name: str, value: Any, seconds: float, settle_s: float = 0.5) -> dict:
    """Run ``settle_s`` (if any), set ``name`` to ``value``, run ``seconds``: the traces of that last run."""
    if settle_s > 0:
        run(sim, settle_s)
    sim.set(name, value)
    return run(sim, seconds)
