"""The server trusts no client value: every GUI update is checked before viser applies it.

viser applies a client's ``GuiUpdateMessage`` to the input's state, echoes it to every other
tab, keeps it for later tabs and only then calls our callbacks; it does not check that a
dropdown's value is one of its options, that a slider's value is in its range, or how large
a value is. So :class:`ClientValueGuard` takes viser's place as the handler of that message
(:func:`app.viser_private.take_over_gui_updates`: the narrowest hook viser offers) and
forwards only values that pass:

* only the ``value`` property may come from a client (not a label, options, visibility);
* a value's size is bounded (:data:`MAX_TEXT_CHARS` characters, no containers);
* its type is the input's type; a dropdown or button group value is one of the options the
  server gave that input; a slider's value is finite and inside its min/max;
* a per-input check registered with :meth:`ClientValueGuard.check` (a parameter's
  :class:`~maglev_core.params.Param` range, the number parser of :mod:`app.number_input`).

A refused value never touches the simulation nor viser's state; the tab that sent it gets a
notification saying why, and the input is sent its value in use again (broadcast, so every
tab shows the value the simulation uses).
"""

from __future__ import annotations

import asyncio
import math
import threading
from collections import deque
from typing import Any, Callable

from . import viser_private

#: longest string a client may send as a value (a preset name, a typed number)
MAX_TEXT_CHARS = 256
#: a typed number is taken when the typing pauses this long
TYPING_PAUSE_S = 1.0

Check = Callable[[Any], "str | None"]   # value -> reason for refusing it, or None


def _describe(value: Any) -> str:
    if isinstance(value, str):
        return repr(value if len(value) <= 40 else value[:40] + "…") + (f" ({len(value)} characters)" if len(value) > 40 else "")
    if isinstance(value, (bytes, bytearray, list, tuple, dict)):
        return f"a {type(value).__name__} of length {len(value)}"
    return repr(value)[:60]


class ClientValueGuard:
    def __init__(self, server: Any, gui: Any = None):
        """Guard the inputs of ``gui``: the server's shared GUI (default), or one tab's own
        (``client.gui``: the timeline folder of app/timeline_panel.py)."""
        self.server = server
        self.gui = server.gui if gui is None else gui
        self._checks: dict[str, Check] = {}
        self._typed: set[str] = set()
        self._timers: dict[tuple[int, str], asyncio.TimerHandle] = {}
        self.refusals: deque[tuple[int, str, str]] = deque(maxlen=200)   # (client id, input label, why)
        self._lock = threading.Lock()
        self._inner = viser_private.take_over_gui_updates(self.gui, self._handle)

    def check(self, handle: Any, check: Check, typed: bool = False) -> None:
        """Add a check for one input (main thread, while the page is built). ``typed``: a
        text input sends every keystroke (``6``, ``6.``, ``6.2e`` …); only the text that
        stands for :data:`TYPING_PAUSE_S` is checked and applied, so a half-typed number
        is neither refused nor applied (``0`` on the way to ``0.0005`` must not reach kd)."""
        uuid = viser_private.uuid_of(handle)
        self._checks[uuid] = check
        if typed:
            self._typed.add(uuid)

    # -- the handler (viser's event loop) ---------------------------------------------
    async def _handle(self, client_id: int, message: Any) -> None:
        if message.uuid in self._typed:
            key = (client_id, message.uuid)
            timer = self._timers.pop(key, None)
            if timer is not None:
                timer.cancel()
            loop = asyncio.get_running_loop()
            self._timers[key] = loop.call_later(
                TYPING_PAUSE_S, lambda: (self._timers.pop(key, None),
                                         loop.create_task(self._decide(client_id, message))))
            return
        await self._decide(client_id, message)

    async def _decide(self, client_id: int, message: Any) -> None:
        handle = viser_private.input_by_uuid(self.gui, message.uuid)
        if handle is None:
            return
        why = self.refusal(handle, message.updates)
        if why is None:
            await self._inner(client_id, message)
            return
        label = viser_private.facts(handle).label
        with self._lock:
            self.refusals.append((client_id, label, why))
        self._snap_back(handle)
        self._notify(client_id, label, why)

    def refusal(self, handle: Any, updates: Any) -> str | None:
        """Why this update of ``handle`` is refused (None: it may pass)."""
        if not isinstance(updates, dict) or set(updates) != {"value"}:
            return "only a value can be changed from the page"
        impl = viser_private.facts(handle)
        value = updates["value"]
        if impl.is_button and impl.options is None:
            return None   # a plain button's click; its value is not used
        if isinstance(value, (bytes, bytearray, dict, list, tuple)) or value is None:
            return f"{_describe(value)} is not a value this input takes"
        if isinstance(value, str) and len(value) > MAX_TEXT_CHARS:
            return f"{_describe(value)} is longer than {MAX_TEXT_CHARS} characters"
        current = impl.value
        if isinstance(current, bool):
            if not isinstance(value, bool):
                return f"{_describe(value)} is not on/off"
        elif isinstance(current, (int, float)):
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                return f"{_describe(value)} is not a number"
            if not math.isfinite(value):
                return f"{_describe(value)} is not a finite number"
            low, high = impl.low, impl.high
            if (low is not None and value < low) or (high is not None and value > high):
                return f"{value:g} is outside {low:g} … {high:g}"
        elif isinstance(current, str):
            if not isinstance(value, str):
                return f"{_describe(value)} is not text"
            options = impl.options
            if options is not None and value not in options:
                return f"{_describe(value)} is not one of this list's choices"
        extra = self._checks.get(impl.uuid)
        return extra(value) if extra is not None else None

    def _snap_back(self, handle: Any) -> None:
        viser_private.send_value(self.gui, handle)

    def _notify(self, client_id: int, label: str, why: str) -> None:
        client = self.server.get_clients().get(client_id)
        if client is None:
            return
        client.add_notification(f"Not applied: {label}", f"{why}. The value in use is kept.",
                                auto_close_seconds=10.0, color="red")
