"""Compare runs: "hold as reference" freezes the current window of every plot of the active
machine (ghost traces, faded and dashed) and a copy of its live figures; they stay while
the user changes settings, until "clear reference".

Built in the plots tab (main thread); :meth:`ReferenceControls.hold` / :meth:`clear` run on
the sim thread (the buttons only queue a command), like every other handle write.
"""

from __future__ import annotations

import re
from typing import Any

import viser

from .request_queue import Kind


#: the live figures' bold header ("**Last 50 ms**", the table's "**Live figures**")
_HEADER = re.compile(r"^\*\*(?:Live )?(.+?)\*\*")


def held_figures(figures: str, t_s: float) -> str:
    """The live figures text as held: its header says it is the reference, e.g.
    "**Reference (held at t = 3.20 s): last 50 ms**" (held and live tables carried the same
    "Last 50 ms" header, the reviewer-walk)."""
    head = f"Reference (held at t = {t_s:.2f} s)"
    text, n = _HEADER.subn(lambda m: f"**{head}: {m.group(1)[0].lower()}{m.group(1)[1:]}**", figures.lstrip(), 1)
    if not n:
        text = f"**{head}**\n\n" + text
    return text + "\n\n*Its traces: dashed, faded in the plots.*"


class ReferenceControls:
    def __init__(self, gui: viser.GuiApi, requests: Any):
        self.buttons = gui.add_button_group("compare runs", ("hold as reference", "clear reference"),
                                            hint="Hold: the plots' current window and figures stay as "
                                                 "faded dashed ghosts while you change settings.")
        self.text = gui.add_markdown("", visible=False)
        self.held: dict[str, str] = {}      # machine -> the figures text held with its traces
        self.buttons.on_click(lambda e: requests.command(
            Kind.HOLD if self.buttons.value == "hold as reference" else Kind.CLEAR_REFERENCE))

    def hold(self, name: str, view: Any, t_s: float) -> None:
        if any([c.hold() for c in view.charts]):
            view.relayout_charts()     # the series changed (see MachineView.relayout_charts)
            figures = view.figures.content
            self.held[name] = held_figures(figures, t_s)
            self.show(name)

    def clear(self, name: str, view: Any) -> None:
        for c in view.charts:
            c.clear_reference()
        view.relayout_charts()
        self.held.pop(name, None)
        self.show(name)

    def show(self, name: str) -> None:
        """The held figures of the machine on screen (or nothing)."""
        text = self.held.get(name)
        self.text.visible = text is not None
        if text is not None:
            self.text.content = text
