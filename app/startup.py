"""The first thing a browser sees: theme, title and "starting the simulator…".

:func:`page_head` runs right after the viser server listens, before the models, trimesh and
the numba kernels are imported (≈ 2 s warm, more cold), so a page opened at the printed
address shows the Maglev Lab title and a starting state at once instead of viser's empty
default panel. The :class:`~app.dashboard.Dashboard` then reuses the status line.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import viser

TITLE = "## Maglev Lab\nXu 2017 magnetic bearing · Hu 2009 maglev table — live simulation"
STARTING = "**starting the simulator…** (loading the models and compiled kernels; a few seconds)"


@dataclass
class PageHead:
    title: Any
    status: Any
    dark: bool


def theme(server: viser.ViserServer, dark: bool) -> None:
    server.gui.configure_theme(control_width="large", dark_mode=dark, show_logo=False,
                               show_share_button=False)


def page_head(server: viser.ViserServer, dark: bool = False) -> PageHead:
    """Theme first (so nothing flashes in viser's defaults), then the title and the status
    line in its starting state."""
    theme(server, dark)
    server.gui.main_panel.dock_right()
    title = server.gui.add_markdown(TITLE)
    status = server.gui.add_markdown(STARTING)
    return PageHead(title, status, dark)
