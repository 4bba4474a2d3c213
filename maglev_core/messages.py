"""The one line a user error is shown as (CLI stderr; the dashboard may use it too).

A message may quote what the user gave (a preset name, a value, a file's text), so its
length is bounded here, once: every line break becomes a space, control characters are
escaped, and a message longer than :data:`MAX_MESSAGE_CHARS` is cut with ``…``.
"""

from __future__ import annotations

#: longest message shown (a long one is a quoted input, not more information)
MAX_MESSAGE_CHARS = 400


def one_line(text: object, limit: int = MAX_MESSAGE_CHARS) -> str:
    """``text`` as one printable line of at most ``limit`` characters."""
    s = " ".join(str(text).split("\n"))
    s = "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in s)
    return s if len(s) <= limit else s[:limit - 1] + "…"
