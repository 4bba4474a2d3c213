"""Text from files, users and errors, shown as text: the one place it is escaped and clipped.

viser renders a markdown element as MDX: raw HTML becomes elements (an ``<iframe srcdoc>``
runs a script) and ``{…}`` is a JavaScript expression, evaluated in the page. So text that
did not come from this program — an uploaded file's name, description or the message about
it, an error's text, a typed value — goes into markdown only through :func:`literal`, which
writes every ASCII punctuation character as a numeric character reference (``<`` →
``&#60;``, ``{`` → ``&#123;``, ``*`` → ``&#42;`` …): MDX then shows it as those characters
and parses none of it as markup, JSX, an expression, emphasis, a link or code. Line breaks
stay line breaks; leading spaces stay (as no-break spaces).

Every such text is also clipped (:func:`clip`): at most :data:`MAX_SHOWN_CHARS` characters
reach a tab (a 110 KB error message went to every tab), the rest replaced by "… (N
characters)". Notifications (plain text in viser's client) take :func:`clip` only.
"""

from __future__ import annotations

import re

from maglev_core.messages import MAX_MESSAGE_CHARS

#: longest text from outside shown in a tab (characters): the CLI's limit for a message
MAX_SHOWN_CHARS = MAX_MESSAGE_CHARS

_PUNCT = re.compile(r"[!-/:-@\[-`{-~]")
_LEAD = re.compile(r"^ +", re.M)


def clip(text: str, limit: int = MAX_SHOWN_CHARS) -> str:
    """``text`` cut to ``limit`` characters, saying how long it was."""
    text = str(text)
    if len(text) <= limit:
        return text
    return text[:limit] + f"… ({len(text)} characters)"


def literal(text: str, limit: int = MAX_SHOWN_CHARS) -> str:
    """Markdown that shows ``text`` (clipped) exactly as it is: no HTML, JSX, expression or
    markdown syntax in it takes effect."""
    text = clip(str(text), limit).replace("\r\n", "\n").replace("\r", "\n").replace("\t", "    ")
    text = "".join(c if c == "\n" or ord(c) >= 32 and ord(c) != 127 else "\ufffd" for c in text)
    out = _PUNCT.sub(lambda m: f"&#{ord(m.group(0))};", text)
    out = _LEAD.sub(lambda m: "&#160;" * len(m.group(0)), out)
    # blank lines part paragraphs; a line break inside one is a hard break (a backslash at its end)
    paragraphs = [p.strip("\n") for p in re.split(r"\n\s*\n", out)]
    return "\n\n".join("\\\n".join(p.split("\n")) for p in paragraphs if p)


def error_line(error: str | None, default: str = "no result") -> str:
    """An error's last line (its message) as :func:`literal` markdown."""
    lines = (error or "").strip().splitlines()
    return literal(lines[-1] if lines else default)
