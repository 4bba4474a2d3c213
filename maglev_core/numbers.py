"""Numbers as people type them, read the same way by the CLI, preset ``--set`` and the dashboard.

Accepted: ASCII decimal notation with an optional sign, a decimal *point* and an optional
exponent (``0.00062``, ``6.2e-4``, ``-5``, ``.5``, ``1E3``). Refused, with a one-line reason:
anything else — a decimal comma (``1,5``), hex (``0x10``), digit grouping (``1_000``),
non-ASCII digits (``٣``, ``１``), ``inf``/``nan``, and values that overflow a float
(``1e309``). Python's ``float()`` accepts several of these, hence this function.
"""

from __future__ import annotations

import math
import re

#: longest text taken as a number (a float needs at most ~24 characters)
MAX_NUMBER_CHARS = 64

_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)


class NumberError(ValueError):
    """Text that is not a number the way this project writes numbers (one line, for users)."""


def parse_number(text: str) -> float:
    """The float ``text`` spells, or :class:`NumberError`."""
    if not isinstance(text, str):
        raise NumberError(f"expected a number, got {type(text).__name__}")
    s = text.strip()
    if len(s) > MAX_NUMBER_CHARS:
        raise NumberError(f"expected a number, got {len(s)} characters")
    if s.lower().lstrip("+-") in ("nan", "inf", "infinity"):
        raise NumberError(f"expected a finite number, got {s!r}")
    if not _NUMBER.fullmatch(s):
        shown = s if s.isprintable() else s.encode("unicode_escape").decode("ascii")
        hint = " (use a decimal point, not a comma)" if "," in s else ""
        raise NumberError(f"expected a number like 0.00062 or 6.2e-4, got {shown!r}{hint}")
    value = float(s)
    if not math.isfinite(value):
        raise NumberError(f"{s} is too large for a floating-point number")
    return value


def format_number(value: float) -> str:
    """The shortest text that :func:`parse_number` reads back as exactly ``value``."""
    if isinstance(value, bool):
        raise TypeError("a bool is not a number here")
    if isinstance(value, int):
        return str(value)
    return repr(float(value))
