"""What people read beside a control, and status colours that need no emoji font.

The label of every input is :attr:`maglev_core.params.Param.label` ("k_g · current-integral
feedback gain [V/(A·s)]"); :func:`help_line` puts the parameter's help sentence right under
it, in small grey text, so nobody has to hover to learn what a control does.

:func:`chip` is a coloured box drawn with HTML/CSS (viser's markdown renders raw HTML), so
a red "touchdown" or a green "stable" shows on machines without an emoji font, where 🟥
was an empty square.
"""

from __future__ import annotations

import html
import re

import viser

from maglev_core.params import Param, ParamSpace

#: status colours (background, text): readable on the light and on the dark theme, the text on its
#: chip ≥ 4.5:1 (WCAG AA; white on Mantine's orange #e8590c was 3.6:1, on its grey #868e96 3.3:1,
#: on its green #2b8a3e 4.4:1)
COLORS = {
    "red": ("#c92a2a", "#ffffff"),
    "orange": ("#c4450a", "#ffffff"),
    "yellow": ("#f59f00", "#1a1a1a"),
    "green": ("#2b7a3b", "#ffffff"),
    "grey": ("#676e75", "#ffffff"),
    "blue": ("#1971c2", "#ffffff"),
}

HELP_STYLE = "font-size:0.82em;line-height:1.25;opacity:0.72;margin:-2px 0 8px 0"


def chip(color: str, text: str) -> str:
    """An inline coloured label (HTML) for markdown: ``chip("red", "touchdown")``."""
    bg, fg = COLORS[color]
    return (f'<span style="background:{bg};color:{fg};padding:1px 7px;border-radius:4px;'
            f'font-weight:600">{html.escape(text)}</span>')


def square(color: str) -> str:
    """A small coloured square (HTML), where the page used an emoji square."""
    bg, _ = COLORS[color]
    return (f'<span style="display:inline-block;width:0.85em;height:0.85em;background:{bg};'
            f'border-radius:2px;vertical-align:-0.1em"></span>')


def help_text(p: Param, space: ParamSpace | None = None) -> str:
    """The help sentence under an input: the unit is in the label already (unit once), a
    checkbox needs no "true|false", and another parameter named in the help (``enable_at_s``)
    reads as that parameter's label words ("switch-on time of the low-power parts")."""
    text = p.help
    if space is not None:
        text = re.sub(r"(?<![\w.])[A-Za-z]\w*_\w+", lambda m: _spoken(space, m.group(0), m.string[:m.start()]), text)
    rng = "" if p.kind == "bool" else f" Range {p.range_text()}."
    when = "" if p.live else " Applies at the next reset."
    return f"{text[:1].upper()}{text[1:]}.{rng}{when}".replace("..", ".")


def _spoken(space: ParamSpace, name: str, before: str) -> str:
    """A parameter's name as people read it: its symbol, else "the" and its label's words
    (only the words after a sign: "−set-point step")."""
    if name not in space.names:
        return name
    q = space[name]
    if q.symbol:
        return q.symbol
    words = q.label.split(" [")[0]
    return words if before.endswith(("−", "-")) else f"the {words}"


def help_line(gui: viser.GuiApi, p: Param, space: ParamSpace | None = None):
    """The help sentence of ``p`` as small text under its input (always visible)."""
    return gui.add_html(f'<div style="{HELP_STYLE}">{html.escape(help_text(p, space))}</div>')


def reason_line(gui: viser.GuiApi, reason: str):
    """Under a disabled input: why this machine does not use it (one line)."""
    return gui.add_html(f'<div style="{HELP_STYLE}">{html.escape("Not used here: " + reason)}</div>')
