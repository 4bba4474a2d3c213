"""The bearing's view: scene, plots, live figures, controls and tour, in the panel's tabs
(the base class and its contract: app/view_base.py)."""

from __future__ import annotations

from typing import Any

import viser

from maglev_core.bearing import params as P
from maglev_core.bearing.scenario import live_metrics

from . import tours
from .panels import Requests, group_folder, tour_in_controls
from .orbit_chart import OrbitScope
from .plots import Series, SpectrumPlot, TimePlot, TimePlotSpec
from .scene_bearing import BearingFrame, BearingScene
from .sim_thread import Run
from .view_base import MachineView, SaturationWatch, Tabs, ViewSettings, _fmt, _status_flags


class BearingView(MachineView):
    name = "bearing"
    FIGURE_WINDOW_S = 0.05   # the CLI report's windows are 50 ms too

    def __init__(self, server: viser.ViserServer, tabs: Tabs, run: Run, requests: Requests):
        self.saturation = SaturationWatch()   # the figures' "at its current limit", while it lasts
        gui = self._begin(server, BearingScene, run)
        values = run.values
        with tabs.controls:
            self.controls = self._param_controls(run, requests, expand=(P.PID, P.LOW_POWER, P.DISTURBANCE))
            #: the linear analysis (issue 5), right after the gains (filled by attach_analysis)
            self.analysis_folder = gui.add_folder(
                "stability (linear analysis)", expand_by_default=True, visible=False,
                order=group_folder(self.controls, P.LOW_POWER).order + 0.5)
            #: the tour beside the controls it moves (issue 8)
            self.tour = tour_in_controls(gui, tours.BEARING, self.controls, requests, "bearing")
        with tabs.plots:
            self.figures = gui.add_markdown("*waiting for data*")
            available = self._channels(run)
            self.time_plots = [
                TimePlot(gui, TimePlotSpec("Coil current [A]", (Series("ix_A", "i_x [A]", "#1971c2"),
                                                                Series("iy_A", "i_y [A]", "#e8590c"))), available),
                TimePlot(gui, TimePlotSpec("Displacement [µm]", (Series("x_um", "x [µm]", "#1971c2"),
                                                                 Series("y_um", "y [µm]", "#e8590c"))), available),
                TimePlot(gui, TimePlotSpec("Supply power [W]", (Series("power_W", "P [W]", "#2f9e44"),)), available),
            ]
            self.spectrum = SpectrumPlot(gui, "ix_A", "i_x [A]", seconds=0.1, f_max_hz=1500.0)
            self.orbit = OrbitScope(gui, limit_um=1.2 * float(values["clearance_um"]))
            self.orbit_charts = [self.orbit]

    def attach_analysis(self, worker: Any) -> None:
        """Fill the analysis folder (main thread, before the sim thread starts): badge,
        k_g root locus, RC speed bands below the speed slider (the sim thread offers the values
        to ``worker``; the panel shows its newest results)."""
        from .stability_panel import BearingStabilityPanel

        self._attach_panel(BearingStabilityPanel(self._gui, self.analysis_folder, worker,
                                                 self.controls.handles["speed_hz"],
                                                 group_folder(self.controls, P.DISTURBANCE),
                                                 below=self.controls.tracks["speed_hz"].slider))

    def set_visible(self, visible: bool) -> None:
        super().set_visible(visible)
        self.orbit.handle.visible = visible

    def publish(self, run: Run, settings: ViewSettings) -> None:
        f = self._frame(run, settings, self.spectrum.seconds)
        if f is None:
            return
        w, tw = f.w, f.tw
        angle = self._spin(run.values["speed_hz"], float(w["t_s"][-1]))
        status = f.sim.status()
        self.scene.update(BearingFrame(float(w["x_um"][-1]), float(w["y_um"][-1]), float(w["ix_A"][-1]),
                                       float(w["iy_A"][-1]), angle, self._touching(f)))
        self._plot(tw, settings)
        self.spectrum.update(w, f.dt)
        if self._frames % 3 == 0:
            self.orbit.update(tw["x_um"], tw["y_um"])
            self.scene.orbit.update(tw["x_um"], tw["y_um"], self.scene.exaggeration)   # 3D inset
        if self._frames % 6 == 0:
            self.figures.content = self._figures(w, status)

    def _figures(self, w: dict, status: dict) -> str:
        m = live_metrics(w, self.FIGURE_WINDOW_S)
        return (
            f"**Last {self.FIGURE_WINDOW_S * 1000:.0f} ms** (the figures `maglev simulate` reports)\n\n"
            f"| | |\n|---|---|\n"
            f"| i_x DC | {_fmt(m['dc_current_A'], 'A')} |\n"
            f"| i_x p-p | {_fmt(m['pp_current_A'], 'A')} |\n"
            f"| i_x RMS | {_fmt(m['rms_current_A'], 'A')} |\n"
            f"| supply current | {_fmt(m['supply_current_A'], 'A')} |\n"
            f"| supply power | {_fmt(m['power_W'], 'W')} |\n"
            f"| offset x / y | {_fmt(m['offset_x_um'], 'µm')} / {_fmt(m['offset_y_um'], 'µm')} |\n"
            f"| orbit p-p x | {_fmt(m['orbit_pp_x_um'], 'µm')} |\n\n"
            + _status_flags(status, saturating=self.saturation(status))
        )


__all__ = ["BearingView", "group_folder"]
