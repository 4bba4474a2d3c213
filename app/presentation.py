"""Presentation mode (lecture hall, 1280×720 projector) and the plots panel.

The live plots sit in their own panel (``viser`` ``add_panel``) docked on the left, the
controls on the right, the 3D view between them, so they can be widened without the controls above them pushing charts off the
screen. :class:`Presentation` owns the "presentation mode" and "dark theme" checkboxes of
the main panel; the sim thread calls :meth:`Presentation.apply` (GUI callbacks only queue the
request). Presentation mode:

* the plots panel is ``PRESENT_WIDTH_PX`` wide and the controls fold into their rail (one
  click opens them), so at 1280×720 two charts and the 3D view are on screen together;
* chart text is ≥ 16 px: axis tick labels through uPlot's ``font`` (canvas text), titles and
  legends through a style sheet (viser's markdown renders raw HTML, ``<style>`` included);
* the figures tables move below the charts;
* the status line (running / paused, machine, speed) and the touchdown / saturation banner,
  on the folded main panel, are mirrored at the top of the plots panel (:meth:`show_status`,
  sim thread), so the room sees "paused" or "touchdown" without opening the controls;
* the controls opened from their rail take their room from the plots panel, not from the 3D
  view (a style sheet rule in the page: :data:`PRESENT_CSS`); their labels are
  :data:`LABEL_PX` on a line of their own, and the status block stays at the top of the plots
  panel while the charts scroll;
* the theme follows the "dark theme" checkbox, which is on the main panel in both modes; in both
  modes and themes the labels' grey is raised to WCAG AA contrast (:data:`BASE_CSS`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable

import viser

from .request_queue import Kind
from .startup import theme

NORMAL_WIDTH_PX = 400
PRESENT_WIDTH_PX = 700
#: chart aspect (width / height of the plotting area): two charts with title and legend fit
#: in 720 px at the presentation width
NORMAL_ASPECT = 1.9
PRESENT_ASPECT = 4.2
#: the presentation look's chart height, px: the plotting area 4.2:1 at the 700 px width (682 px
#: wide), kept when the panel narrows beside the opened controls
PRESENT_CHART_PX = 162
FONT_PX = 16

#: the plots panel in the page: viser docks it left (``dock_left``) and marks its region
PLOTS_REGION = '[data-dock-region="left"]'
#: the controls (viser's main panel), docked right
CONTROLS_REGION = '[data-dock-region="right"]'
#: the controls' width when open (viser's ``control_width="large"``, as measured in the page) and the
#: 3D view's least width beside both panels (the normal mode's at 1280×720: 1280 − 404 − 388)
CONTROLS_PX = 388
VIEW_MIN_PX = 488
#: label text in presentation mode (viser draws input labels at 0.875 em ≈ 13 px, in a 7 em column
#: where "k_g · current-integral feedback gain [V/(A·s)]" took three lines)
LABEL_PX = 14
#: text colours viser's labels and hints use (Mantine's "dimmed"), raised to WCAG AA (≥ 4.5:1) on
#: the panels' background: Mantine's own are #868e96 on #ffffff (3.3:1) and #828282 on #242424
#: (4.0:1); these are 6.4:1 and 6.2:1
DIMMED = {False: "#5c5f66", True: "#a3a3a3"}
#: class of a mark in the status line's copy (:meth:`Presentation.show_status`): its block stays
#: at the top of the plots panel while the charts scroll under it
STATUS_MARK = "maglev-status"

#: both modes: the dimmed text colour of each theme (Mantine puts the scheme on ``<html>``)
BASE_CSS = f"""<style>
:root[data-mantine-color-scheme="light"] {{ --mantine-color-dimmed: {DIMMED[False]} !important; }}
:root[data-mantine-color-scheme="dark"] {{ --mantine-color-dimmed: {DIMMED[True]} !important; }}
</style>"""

#: the controls opened from their rail (viser then draws the right region's handle): the plots
#: panel narrows to what leaves the 3D view ``VIEW_MIN_PX`` (never below the normal mode's width),
#: instead of the 3D view shrinking to 188 px between a 704 px plots panel and the controls. In
#: the page, not the server: viser never reports a rail opened in the browser, and each tab has
#: its own rail.
_OPEN = f'[data-dock-root]:has(> {CONTROLS_REGION} > [data-dock-region-handle])'
_PLOTS_OPEN_W = f"clamp({NORMAL_WIDTH_PX + 4}px, calc(100vw - {CONTROLS_PX + VIEW_MIN_PX}px), {PRESENT_WIDTH_PX + 4}px)"

#: titles, legends and the plots panel's text, large (uPlot's own CSS uses 0.7–0.875 em; viser's
#: tabs, compact buttons, labels and markdown in the panel are 11–13 px, too small for a room);
#: the controls' labels ≥ ``LABEL_PX`` on a line of their own above the input; the status block
#: sticky; the plots panel yielding to the opened controls (above)
PRESENT_CSS = f"""<style>
.uplot .u-title {{ font-size: {FONT_PX + 4}px !important; }}
.uplot .u-legend {{ font-size: {FONT_PX}px !important; margin: 0 !important; }}
.uplot .u-legend .u-value {{ color: var(--mantine-color-text) !important; }}
{PLOTS_REGION} [role=tab], {PLOTS_REGION} [role=tab] span,
{PLOTS_REGION} label, {PLOTS_REGION} .mantine-Button-label,
{PLOTS_REGION} .mantine-Text-root, {PLOTS_REGION} td, {PLOTS_REGION} th {{ font-size: {FONT_PX}px !important; }}
{PLOTS_REGION} button.mantine-Button-root {{ height: auto !important; min-height: 30px; padding: 3px 10px !important; }}
{PLOTS_REGION} div:has(> p > .{STATUS_MARK}) {{ position: sticky; top: 0; z-index: 3; max-width: 100% !important;
  background: var(--mantine-color-body); padding-top: 4px; box-shadow: 0 1px 0 var(--mantine-color-default-border); }}
{CONTROLS_REGION} .mantine-Flex-root:has(> div > .mantine-Text-root > label[for]) {{ flex-direction: column !important;
  align-items: stretch !important; }}
{CONTROLS_REGION} .mantine-Flex-root > div:has(> .mantine-Text-root > label[for]) {{ width: auto !important; padding-bottom: 2px; }}
{CONTROLS_REGION} .mantine-Text-root:has(> label[for]) {{ font-size: {LABEL_PX}px !important; line-height: 1.3 !important;
  letter-spacing: normal !important; overflow-wrap: normal !important; }}
{CONTROLS_REGION} .mantine-Input-input {{ font-size: {LABEL_PX}px !important; }}
{_OPEN} > {PLOTS_REGION}, {_OPEN} > div:has(+ {PLOTS_REGION}),
{_OPEN} > {PLOTS_REGION} > div:not([data-dock-region-handle]):not([data-dock-region-resize]) > div {{
  width: {_PLOTS_OPEN_W} !important; }}
{_OPEN} > div:first-child {{ left: {_PLOTS_OPEN_W} !important; }}
</style>"""


def build_plot_panel(server: viser.ViserServer) -> tuple[Any, Any, Any, Any]:
    """The plots panel, docked between the 3D view and the controls; its tabs: plots, Bode, and
    the bearing's parameter map (its own tab, found at once; it was a folded section at the
    bottom of a ≈ 3000 px controls column)."""
    panel = server.gui.add_panel()
    plots = panel.add_tab("plots")
    bode = panel.add_tab("Bode / ISO")
    gain_map = panel.add_tab("parameter map")
    panel.dock_left()      # its own region: its width does not share the controls' region
    panel.set_width(NORMAL_WIDTH_PX)
    return panel, plots, bode, gain_map


@dataclass
class Presentation:
    server: viser.ViserServer
    panel: Any
    toggle: Any
    dark: Any
    style: Any
    status: Any                                     # the status line's copy in the plots panel
    present: bool = False
    status_text: str = ""                           # the status line's text (written when shown)
    charts: list = field(default_factory=list)      # objects with .style(big: bool)
    figures: list = field(default_factory=list)     # markdown handles shown beside the charts
    _orders: dict = field(default_factory=dict)     # their original order

    @classmethod
    def build(cls, server: viser.ViserServer, panel: Any, plots_tab: Any, requests: Any, present: bool,
              dark: bool) -> "Presentation":
        gui = server.gui
        with plots_tab:    # the style sheet where it is always rendered (the controls may be folded)
            style = gui.add_html(BASE_CSS)
            status = gui.add_markdown("", visible=False)
        toggle = gui.add_checkbox("presentation mode", present,
                                  hint="Large charts and text for a projector (also: maglev dashboard --present).")
        dark_cb = gui.add_checkbox("dark theme", dark, hint="Dark page and charts.")
        toggle.on_update(lambda e: requests.command(Kind.PRESENT, bool(toggle.value)))
        dark_cb.on_update(lambda e: requests.command(Kind.DARK, bool(dark_cb.value)))
        return cls(server, panel, toggle, dark_cb, style, status)

    def register(self, charts: Iterable[Any], figures: Iterable[Any]) -> None:
        """Charts to restyle and figures to move below them; registered while presentation mode
        is on (a machine's view built when first shown), they take its look at once."""
        charts, figures = list(charts), list(figures)
        self.charts.extend(charts)
        self._theme_charts(charts)
        for f in figures:
            self.figures.append(f)
            self._orders[id(f)] = f.order    # viser's default orders grow process-wide
        if self.present:
            for c in charts:
                c.style(True)
            self._place_figures()

    def show_status(self, text: str) -> None:
        """The status line's text (sim thread): copied to the plots panel while it is shown."""
        if self.present and text != self.status_text:
            self.status.content = _marked(text)
        self.status_text = text

    def apply(self, on: bool) -> None:
        """Switch presentation mode (sim thread, or the main thread before it starts)."""
        self.present = on
        self.toggle.value = on
        if on:   # the controls fold into their rail (one click opens them)
            self.server.gui.main_panel.minimize()
            self.panel.expand()
        else:
            self.server.gui.main_panel.expand()
        self.panel.set_width(PRESENT_WIDTH_PX if on else NORMAL_WIDTH_PX)
        self.style.content = BASE_CSS + (PRESENT_CSS if on else "")
        if on:
            self.status.content = _marked(self.status_text)
        self.status.visible = on
        self._style_charts(on)

    def _style_charts(self, on: bool) -> None:
        for c in self.charts:
            c.style(on)
        self._place_figures()

    def _place_figures(self) -> None:
        """Below every chart in presentation mode, or back to where each was."""
        below = max((c.handle.order for c in self.charts if hasattr(c, "handle")), default=0.0) + 1.0
        for k, f in enumerate(self.figures):
            f.order = below + 0.01 * k if self.present else self._orders[id(f)]

    def set_dark(self, dark: bool) -> None:
        self.dark.value = dark
        theme(self.server, dark)
        self._theme_charts(self.charts)

    def _theme_charts(self, charts: Iterable[Any]) -> None:
        """Charts drawn on the server (the orbit chart's picture) take the page's theme."""
        for c in charts:
            if hasattr(c, "set_dark"):
                c.set_dark(bool(self.dark.value))


def _marked(status: str) -> str:
    """The status line's copy with :data:`STATUS_MARK` in its first paragraph (what the style
    sheet keeps in view)."""
    return f'<span class="{STATUS_MARK}"></span>{status}'
