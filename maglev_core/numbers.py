"""Numbers as people type them, read the same way by the CLI, preset ``--set`` and the dashboard.

Accepted: ASCII decimal notation with an optional sign, a decimal *point* and an optional
exponent (``0.00062``, ``6.2e-4``, ``-5``, ``.5``, ``1E3``). Refused, with a one-line reason:
anything else — a decimal comma (``1,5``), hex (``0x10``), digit grouping (``1_000``),
non-ASCII digits (``٣``, ``１``), ``inf``/``nan``, and values that overflow a float
(``1e309``). Python's ``float()`` and ``int()`` accept several of these, hence this module.

Whole numbers (:func:`parse_whole`: counts, seeds, ports) are ASCII digits with an optional
sign. **Every numeric command-line option** goes through :func:`number_arg` or
:func:`whole_arg` (argparse types built on these two parsers), and every number inside an
option's text (``--grid kg=0:1500:41``, ``--vary …=uniform:A:B``) through :func:`parse_number`.
"""

from __future__ import annotations

import argparse
import math
import re
from typing import Callable

#: longest text taken as a number (a float needs at most ~24 characters)
MAX_NUMBER_CHARS = 64

_NUMBER = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)
_WHOLE = re.compile(r"[+-]?[0-9]+", re.ASCII)


class NumberError(ValueError):
    """Text that is not a number the way this project writes numbers (one line, for users)."""


def _text(text: str, what: str) -> str:
    """``text`` stripped, if it is a string of a plausible length for a number."""
    if not isinstance(text, str):
        raise NumberError(f"expected {what}, got {type(text).__name__}")
    s = text.strip()
    if len(s) > MAX_NUMBER_CHARS:
        raise NumberError(f"expected {what}, got {len(s)} characters")
    return s


def _shown(s: str) -> str:
    return repr(s if s.isprintable() else s.encode("unicode_escape").decode("ascii"))


def parse_number(text: str) -> float:
    """The float ``text`` spells, or :class:`NumberError`."""
    s = _text(text, "a number")
    if s.lower().lstrip("+-") in ("nan", "inf", "infinity"):
        raise NumberError(f"expected a finite number, got {s!r}")
    if not _NUMBER.fullmatch(s):
        hint = " (use a decimal point, not a comma)" if "," in s else ""
        raise NumberError(f"expected a number like 0.00062 or 6.2e-4, got {_shown(s)}{hint}")
    value = float(s)
    if not math.isfinite(value):
        raise NumberError(f"{s} is too large for a floating-point number")
    return value


def parse_whole(text: str) -> int:
    """The whole number ``text`` spells (ASCII digits, optional sign), or :class:`NumberError`."""
    s = _text(text, "a whole number")
    if not _WHOLE.fullmatch(s):
        raise NumberError(f"expected a number like 42 (a whole number), got {_shown(s)}")
    return int(s)


def number_arg(text: str) -> float:
    """argparse type: :func:`parse_number`, its one-line reason as argparse's error."""
    try:
        return parse_number(text)
    except NumberError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def whole_arg(low: int | None = None, high: int | None = None) -> Callable[[str], int]:
    """argparse type: :func:`parse_whole` within ``[low, high]`` (either end optional)."""
    def parse(text: str) -> int:
        try:
            value = parse_whole(text)
        except NumberError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
        if (low is not None and value < low) or (high is not None and value > high):
            want = (f"{low} … {high}" if low is not None and high is not None
                    else f"≥ {low}" if low is not None else f"≤ {high}")
            raise argparse.ArgumentTypeError(f"must be a whole number {want}, got {value}")
        return value

    parse.__name__ = "whole number"      # argparse names the type in some messages
    return parse


def format_number(value: float) -> str:
    """The shortest text that :func:`parse_number` reads back as exactly ``value``."""
    if isinstance(value, bool):
        raise TypeError("a bool is not a number here")
    if isinstance(value, int):
        return str(value)
    return repr(float(value))
