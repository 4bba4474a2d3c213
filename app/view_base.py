"""What every machine view is to the dashboard (:class:`MachineView`), and what it is given.

A view is built once (main thread, before the sim thread starts): its scene, its controls in
the controls tab, its charts and live figures in the plots tab, its stability panel. From
then on only the sim thread calls it, through the dashboard: :meth:`~MachineView.publish`
every frame, :meth:`~MachineView.show_values` after a reset or a preset,
:meth:`~MachineView.on_action` after a simulator action, :meth:`~MachineView.set_visible`
when the machine is switched. Every number it shows comes from ``maglev_core``.

A new machine (a view class) subclasses :class:`MachineView`, builds its handles in
``__init__`` and registers in ``app/dashboard.py``'s ``VIEWS``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .numbers import fmt
from .panels import ParamControls


@dataclass
class Tabs:
    controls: Any
    plots: Any
    tour: Any


@dataclass
class ViewSettings:
    exaggeration: float | None = None   # None: the scene's default (real touchdown = drawn contact)
    window_s: float = 0.2


def _fmt(x: float, unit: str, digits: int = 3) -> str:
    return fmt(x, unit, digits)   # meaningful digits, 0 below the model's resolution (numbers.py)


class MachineView:
    """The base class of every machine view. Subclasses set the attributes below in
    ``__init__`` and implement :meth:`publish` and :meth:`attach_analysis`."""

    name: str
    scene: Any                        # has .set_visible, .default_exaggeration
    controls: ParamControls
    tour: Any                         # app.panels.Tour
    figures: Any                      # the live figures (markdown handle)
    time_plots: list                  # app.plots.TimePlot
    spectrum: Any = None              # app.plots.SpectrumPlot, if the view has one
    analysis_folder: Any = None       # where attach_analysis puts the stability panel
    stability: Any = None             # the stability panel (update(values) every frame)

    @property
    def charts(self) -> list:
        """Every chart of the view (time plots, then the spectrum if any): presentation mode
        restyles them, "hold as reference" freezes them."""
        return [*self.time_plots, *([self.spectrum] if self.spectrum is not None else [])]

    def attach_analysis(self, worker: Any) -> None:
        """Main thread, before the sim thread starts: build the stability panel on ``worker``
        in :attr:`analysis_folder` (see :meth:`_attach_panel`)."""
        raise NotImplementedError

    def _attach_panel(self, panel: Any) -> None:
        self.stability = panel
        self.analysis_folder.visible = self.controls.folders[0].visible

    def publish(self, run: Any, settings: ViewSettings) -> None:
        """Sim thread, every frame: scene, charts, figures, stability panel."""
        raise NotImplementedError

    def show_values(self, run: Any) -> None:
        """Sim thread, after a reset or a preset: the controls show ``run.values``; a held
        spectrum scale starts again."""
        self.controls.show(run.values)
        if self.spectrum is not None:
            self.spectrum.reset_scale()

    def on_action(self, run: Any, action: str) -> None:
        """Sim thread: ``action`` was triggered on ``run`` (default: nothing to show)."""

    def set_visible(self, visible: bool) -> None:
        self.scene.set_visible(visible)
        self.controls.set_visible(visible)
        self.tour.set_visible(visible)
        if self.analysis_folder is not None:
            self.analysis_folder.visible = visible and self.stability is not None
        for c in self.charts:
            c.handle.visible = visible
        self.figures.visible = visible

    def _update_stability(self, values: dict) -> None:
        if self.stability is not None:
            self.stability.update(values)


__all__ = ["MachineView", "Tabs", "ViewSettings"]
