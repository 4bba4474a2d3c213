"""The common shape of a simulator: parameters in, traces out.

Data flows one way: parameter values -> model coefficients -> sampled simulation ->
traces (a dict of equally long NumPy arrays, one per :class:`Channel`) -> metrics and
plots. A simulator knows nothing about any GUI. It is driven by one thread (the CLI's
main thread or the dashboard's sim loop); other threads may call :meth:`Simulator.set`
and :meth:`Simulator.trigger`, which only queue a change that the next
:meth:`Simulator.advance` applies before its first step.
"""

from __future__ import annotations

import threading
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Any, ClassVar, Mapping

import numpy as np

from .params import ParamError, ParamSpace

Traces = dict[str, np.ndarray]


@dataclass(frozen=True)
class Channel:
    """One recorded signal: key in the traces dict (unit in the name), and a display label."""

    name: str
    label: str


class Simulator(ABC):
    """Base class of the per-system simulators (see ``maglev_core.bearing`` / ``maglev_core.table``)."""

    space: ClassVar[ParamSpace]
    channels: ClassVar[tuple[Channel, ...]]
    actions: ClassVar[tuple[str, ...]] = ()

    def __init__(self, values: Mapping[str, Any]):
        self.space.check_complete(values, f"{self.space.system} simulator")
        self._values = self.space.coerce_all(values)
        self._pending: dict[str, Any] = {}
        self._actions: list[str] = []
        self._lock = threading.Lock()
        self.reset()

    # -- thread-safe requests --------------------------------------------------------
    def set(self, name: str, value: Any) -> Any:
        """Queue a new value for ``name`` (validated now); it applies at the next step."""
        coerced = self.space.coerce(name, value)
        with self._lock:
            self._pending[name] = coerced
        return coerced

    def trigger(self, action: str) -> None:
        """Queue a one-shot action (e.g. ``"push"``) for the next step."""
        if action not in self.actions:
            raise ParamError(f"unknown action {action!r} for {self.space.system} "
                             f"(known: {', '.join(self.actions) or 'none'})")
        with self._lock:
            self._actions.append(action)

    @property
    def values(self) -> dict[str, Any]:
        """Current parameter values (a copy; queued changes not yet applied are not included)."""
        return dict(self._values)

    # -- driven by the owning thread ---------------------------------------------------
    def advance(self, n_steps: int) -> Traces:
        """Apply queued changes, then simulate ``n_steps`` samples and return their traces."""
        with self._lock:
            pending, self._pending = self._pending, {}
            actions, self._actions = self._actions, []
        if pending:
            old = self._values
            self._values = {**old, **pending}
            self._apply(old, pending)
        for action in actions:
            self._do_action(action)
        return self._advance(int(n_steps))

    def reset(self) -> None:
        """Return to the initial state of the current parameter values (t = 0)."""
        self._reset()

    @property
    @abstractmethod
    def t_s(self) -> float:
        """Simulated time of the next sample, s."""

    @property
    @abstractmethod
    def dt_s(self) -> float:
        """Sample period, s."""

    @abstractmethod
    def status(self) -> dict[str, Any]:
        """Flags about what happened so far, e.g. ``{"touchdown": False, "saturated": False}``."""

    @abstractmethod
    def _reset(self) -> None: ...

    @abstractmethod
    def _apply(self, old: Mapping[str, Any], changed: Mapping[str, Any]) -> None:
        """Take new values into the model without losing the physical state."""

    @abstractmethod
    def _advance(self, n_steps: int) -> Traces: ...

    def _do_action(self, action: str) -> None:  # pragma: no cover - systems with actions override
        raise ParamError(f"unknown action {action!r}")


def concat_traces(chunks: list[Traces]) -> Traces:
    """Join consecutive trace chunks into one."""
    if not chunks:
        return {}
    return {k: np.concatenate([c[k] for c in chunks]) for k in chunks[0]}
