"""Number inputs that read what people type: a text input, parsed on the server.

viser's number input parses in the browser (Mantine's NumberInput): ``6.2e-4`` became −6.24
and then 0, ``1e308`` became 1308, ``0x10`` 10 and ``1,5`` 15, all silently. So numeric
parameters without a slider are text inputs; the server reads them with
:func:`maglev_core.numbers.parse_number` (decimal point, scientific notation, nothing else)
and the parameter's own range. What is refused never reaches the simulation: the
:class:`~app.validation.ClientValueGuard` sends the tab a message and the input its value
in use again.
"""

from __future__ import annotations

from typing import Any, Callable

from maglev_core.numbers import format_number
from maglev_core.params import Param, ParamError


def add_number_text(gui: Any, label: str, value: float, hint: str) -> Any:
    """A text input showing ``value`` exactly (``0.00062``, ``1e-05``)."""
    return gui.add_text(label, format_number(value), hint=hint)


def param_check(p: Param) -> Callable[[Any], str | None]:
    """The guard's check for a parameter input: the reason a value is refused, or None."""
    def check(value: Any) -> str | None:
        try:
            p.coerce(value)
        except ParamError as exc:
            return str(exc)
        return None
    return check


def shown(value: Any) -> str:
    """How a number input shows a value the simulation uses."""
    return format_number(value)
