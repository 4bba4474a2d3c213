"""What the page may ask of the simulation: named requests on one queue (GUI callbacks → sim thread).

Data flows one way: a GUI callback (any thread) builds a :class:`Request` and puts it on the
:class:`RequestQueue`; it never touches a simulator or a handle. The sim thread
(:mod:`app.sim_thread`) takes the requests off before its next step and carries them out;
the ones in :data:`PAGE_KINDS` change only what the page shows, so the sim thread hands them
to the page (``Page.view``) in the same frame. Nothing is ever sent back to the caller.

An unknown kind is an error where it is queued (``ValueError``, in the caller's thread): it
never reaches the sim thread and never silently becomes something else. So is a value of the
wrong type for its kind (:func:`checked_value`: a number that is not a finite number, a
switch that is not on/off, a name that is not text): a bad value stops at the caller and can
never stop the simulation (issue 20: an ``UploadedFile`` as the exaggeration did).
"""

from __future__ import annotations

import enum
import math
import queue
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Mapping

from maglev_core.params import ParamSpace


class Kind(enum.Enum):
    """Every request there is. The value is the name callers (and tests) may use."""

    # simulation requests: the sim thread carries them out itself
    SET = "set"                        # system, name = Param, value (already coerced)
    TRIGGER = "trigger"                # system, name = simulator action ("step", "push")
    RUN = "run"
    PAUSE = "pause"
    RUN_PAUSE = "run_pause"            # run when paused, pause when running (the Space key)
    RESET = "reset"
    SPEED = "speed"                    # value = simulated s per wall s
    SYSTEM = "system"                  # value = machine to show and run
    PRESET = "preset"                  # value = a label of the preset dropdown
    PAPER_VALUES = "paper_values"      # the active machine's reference preset, then reset
    SETUP = "setup"                    # system, value = validated values, name = the base preset (or None)
    # page requests: the sim thread passes them to the page (Page.view), in its frame
    EXPORT = "export"                  # value = the asking client (None: every tab)
    DOWNLOAD_SETUP = "download_setup"  # value = the asking client
    REPORT = "report"                  # value = the asking client: the standards report (app/report_job.py)
    EXAGGERATION = "exaggeration"      # value = drawn displacement factor
    WINDOW = "window"                  # value = plot window in s
    HOLD = "hold"                      # hold the plots as a reference
    CLEAR_REFERENCE = "clear_reference"
    PRESENT = "present"                # value = bool
    DARK = "dark"                      # value = bool


PAGE_KINDS = frozenset({Kind.EXPORT, Kind.DOWNLOAD_SETUP, Kind.REPORT, Kind.EXAGGERATION, Kind.WINDOW, Kind.HOLD,
                        Kind.CLEAR_REFERENCE, Kind.PRESENT, Kind.DARK})


#: kinds whose value is a number: (lowest allowed, whether the lowest itself is allowed)
_NUMBER_KINDS = {Kind.SPEED: (0.0, False), Kind.EXAGGERATION: (0.0, True), Kind.WINDOW: (0.0, False)}
_BOOL_KINDS = frozenset({Kind.PRESENT, Kind.DARK})
_TEXT_KINDS = frozenset({Kind.SYSTEM, Kind.PRESET})


def checked_value(kind: Kind, value: Any) -> Any:
    """``value`` as the request ``kind`` carries it, or ``ValueError`` saying why not."""
    if kind in _NUMBER_KINDS:
        low, inclusive = _NUMBER_KINDS[kind]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                or value < low or (value == low and not inclusive):
            raise ValueError(f"request {kind.value!r} needs a finite number above {low:g}, not {type(value).__name__}")
        return float(value)
    if kind in _BOOL_KINDS and not isinstance(value, bool):
        raise ValueError(f"request {kind.value!r} needs on/off, not {type(value).__name__}")
    if kind in _TEXT_KINDS and not isinstance(value, str):
        raise ValueError(f"request {kind.value!r} needs a name, not {type(value).__name__}")
    return value


def kind_of(kind: Kind | str) -> Kind:
    """The :class:`Kind` named ``kind``; anything else is a ``ValueError`` naming the known ones."""
    if isinstance(kind, Kind):
        return kind
    try:
        return Kind(kind)
    except ValueError:
        known = ", ".join(k.value for k in Kind)
        raise ValueError(f"unknown request {kind!r} (known: {known})") from None


@dataclass(frozen=True)
class Request:
    """One queued request. ``system``/``name`` only where the kind says (SET, TRIGGER, SETUP)."""

    kind: Kind
    value: Any = None
    system: str | None = None
    name: str | None = None
    stamp: float = field(default_factory=time.monotonic)   # when it was queued (latency figures)

    def __post_init__(self) -> None:
        if not isinstance(self.kind, Kind):
            raise TypeError(f"Request.kind must be a Kind, not {self.kind!r}")


class RequestQueue:
    """The one way into the simulation. GUI callbacks (any thread) call :meth:`set_param`,
    :meth:`trigger` or :meth:`command`; the sim thread calls :meth:`take` and :meth:`wait`."""

    def __init__(self, spaces: Mapping[str, ParamSpace]):
        self._spaces = dict(spaces)
        self._q: queue.SimpleQueue = queue.SimpleQueue()
        self._wake = threading.Event()

    # -- any thread -------------------------------------------------------------------
    def put(self, request: Request) -> None:
        if not isinstance(request, Request):
            raise TypeError(f"not a Request: {request!r}")
        self._q.put(request)
        self._wake.set()

    def set_param(self, system: str, name: str, value: Any) -> None:
        """Queue a parameter change; ``value`` is coerced by its Param here (a bad value
        raises :class:`~maglev_core.params.ParamError` in the caller's thread)."""
        self.put(Request(Kind.SET, self._spaces[system].coerce(name, value), system=system, name=name))

    def trigger(self, system: str, action: str) -> None:
        self.put(Request(Kind.TRIGGER, system=system, name=action))

    def command(self, kind: Kind | str, value: Any = None) -> None:
        """Queue a request that needs no system/name (run, reset, preset, window, …); its value
        is checked here (:func:`checked_value`)."""
        k = kind_of(kind)
        if k in (Kind.SET, Kind.TRIGGER, Kind.SETUP):
            raise ValueError(f"request {k.value!r} needs a system: use set_param / trigger / setup")
        self.put(Request(k, checked_value(k, value)))

    def setup(self, system: str, values: Mapping[str, Any], base: str | None) -> None:
        """Queue an uploaded, already validated setup of ``system`` (loaded like a preset)."""
        self.put(Request(Kind.SETUP, dict(values), system=system, name=base))

    # -- the sim thread ---------------------------------------------------------------
    def take(self) -> Request | None:
        """The next request, or None."""
        try:
            return self._q.get_nowait()
        except queue.Empty:
            return None

    def wait(self, timeout: float) -> None:
        """Sleep up to ``timeout`` s, or until a request (or :meth:`wake`) arrives."""
        self._wake.wait(max(0.0, timeout))
        self._wake.clear()

    def wake(self) -> None:
        self._wake.set()


__all__ = ["Kind", "PAGE_KINDS", "Request", "RequestQueue", "checked_value", "kind_of"]
