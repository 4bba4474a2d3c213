"""PNGs of the charts as shown (issue 27, "export what you see"): a tab's timeline charts — the
:data:`~app.timeline_panel.WINDOW_S` ending at the moment the tab shows (the present when live),
the same channels, labels and colours as its two charts (:data:`~app.timeline_panel.CHARTS`) —
drawn with matplotlib (Agg, its object API: no pyplot state, safe on the export's worker thread)
into one PNG, the moment and the machine in its title.

The page's own uPlot canvases are drawn in the browser, which viser does not read back; this
draws the same data the tab's charts were given (the timeline's window), so what the file shows
is what the tab shows.
"""

from __future__ import annotations

import io
from typing import Any

import numpy as np

from .export import CsvExporter, Progress

DPI = 110


def charts_png(charts: tuple, window: dict, t_moment_s: float, title: str, exact: bool = True) -> bytes:
    """One PNG with a panel per chart of ``charts`` (``((title, ((channel, label, colour), …)), …)``)
    over ``window`` (the timeline's channels; time axis: t − moment)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 2.4 * max(1, len(charts))), dpi=DPI)
    FigureCanvasAgg(fig)
    x = np.asarray(window.get("t_s", np.zeros(0))) - t_moment_s
    for k, (chart_title, series) in enumerate(charts):
        ax = fig.add_subplot(len(charts), 1, k + 1)
        for name, label, colour in series:
            if name in window and len(window[name]) == len(x):
                ax.plot(x, np.asarray(window[name]), color=colour, lw=1.2, label=label)
        ax.set_title(chart_title, fontsize=10, loc="left")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
        if k == len(charts) - 1:
            ax.set_xlabel("t − moment [s]" + ("" if exact else " (1 ms min/max envelope)"))
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return buf.getvalue()


class ChartPngExporter(CsvExporter):
    """The charts' download: the CSV export's limits, the PNG drawn on its worker thread."""

    def content(self, client: Any, filename: str, job: dict, header: str) -> tuple[bytes, Progress | None]:
        progress = (Progress(client, filename, {}, what="chart PNG", about=f"{len(job['charts'])} charts")
                    if client is not None else None)
        return charts_png(job["charts"], job["window"], job["t_s"], header or filename, job["exact"]), progress
