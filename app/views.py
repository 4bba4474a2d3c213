"""One view per machine: its scene, plots, live figures, controls and tour, in the panel's tabs.

A view is built once (main thread, before the sim thread starts) and from then on only
the sim thread calls :meth:`publish`, :meth:`show_values` and :meth:`set_visible`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import viser

from maglev_core import metrics
from maglev_core.bearing import params as P

from . import tours
from .numbers import fmt
from .panels import SCENARIO_ONLY, ParamControls, Requests, action_buttons, tour_in_controls
from .plots import OrbitScope, Series, SpectrumPlot, TimePlot, TimePlotSpec
from .scene_bearing import BearingFrame, BearingScene
from .sim_thread import Run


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


class AnalysisFeed:
    """The base class of both machine views: what they share with the stability panel
    (issue 5) — every value change goes to the analysis worker, and the panel shows the newest
    results — and the hooks the dashboard calls on every view."""

    name: str
    controls: ParamControls
    analysis_folder: Any
    analysis_hooks: list[Callable[[dict], None]]
    stability: Any
    _analysed: dict | None

    def attach_analysis(self, worker: Any) -> None:
        """Main thread, before the sim thread starts: build the stability panel on ``worker``."""
        raise NotImplementedError

    def on_action(self, run: Run, action: str) -> None:
        """Sim thread: ``action`` was triggered on ``run`` (default: nothing to show)."""

    def _attach_panel(self, panel: Any, worker: Any) -> None:
        """Main thread, before the sim thread starts."""
        self.stability = panel
        self.analysis_hooks.append(lambda values: worker.submit(self.name, values))
        self.analysis_folder.visible = self.controls.folders[0].visible

    def _offer_values(self, run: Run) -> None:
        """The one route by which values reach the analysis: when they differ from the last
        ones sent (a slider, a preset, a reset), the hooks get a copy."""
        if run.values != self._analysed:
            self._analysed = dict(run.values)
            for hook in self.analysis_hooks:
                hook(dict(run.values))

    def _feed_analysis(self, run: Run) -> None:
        """Sim thread, every publish: offer the values; the panel shows the newest results."""
        self._offer_values(run)
        if self.stability is not None:
            self.stability.update(run.values)


class BearingView(AnalysisFeed):
    name = "bearing"
    FIGURE_WINDOW_S = 0.05   # the CLI report's windows are 50 ms too

    def __init__(self, server: viser.ViserServer, tabs: Tabs, run: Run, requests: Requests):
        gui = server.gui
        values = run.values
        self.scene = BearingScene(server, values)
        self.analysis_hooks: list[Callable[[dict], None]] = []   # issue 5: stability badge / root locus
        with tabs.controls:
            self.controls = ParamControls(gui, run.system.space, values, requests,
                                          expand=(P.PID, P.LOW_POWER, P.DISTURBANCE))
            #: the linear analysis (issue 5), right after the gains (filled by attach_analysis)
            self.analysis_folder = gui.add_folder(
                "stability (linear analysis)", expand_by_default=True, visible=False,
                order=group_folder(self.controls, P.LOW_POWER).order + 0.5)
            #: the tour beside the controls it moves (issue 8)
            self.tour = tour_in_controls(gui, tours.BEARING, self.controls, requests, "bearing")
        with tabs.plots:
            self.figures = gui.add_markdown("*waiting for data*")
            available = {c.name for c in run.system.Simulator.channels}
            self.time_plots = [
                TimePlot(gui, TimePlotSpec("Coil current [A]", (Series("ix_A", "i_x [A]", "#1971c2"),
                                                                Series("iy_A", "i_y [A]", "#e8590c"))), available),
                TimePlot(gui, TimePlotSpec("Displacement [µm]", (Series("x_um", "x [µm]", "#1971c2"),
                                                                 Series("y_um", "y [µm]", "#e8590c"))), available),
                TimePlot(gui, TimePlotSpec("Supply power [W]", (Series("power_W", "P [W]", "#2f9e44"),)), available),
            ]
            self.spectrum = SpectrumPlot(gui, "ix_A", "i_x [A]", seconds=0.1, f_max_hz=1500.0)
            self.orbit = OrbitScope(gui, limit_um=1.2 * float(values["clearance_um"]))
        self._angle = 0.0
        self._t_last: float | None = None
        self._frame = 0
        self._gui = gui
        self.stability: Any = None
        self._analysed: dict | None = None

    def attach_analysis(self, worker: Any) -> None:
        """Fill the analysis folder (main thread, before the sim thread starts): badge,
        k_g root locus, RC speed bands below the speed slider; feed it every value change."""
        from .stability_panel import BearingStabilityPanel

        self._attach_panel(BearingStabilityPanel(self._gui, self.analysis_folder, worker,
                                                 self.controls.handles["speed_hz"],
                                                 group_folder(self.controls, P.DISTURBANCE)), worker)

    def set_visible(self, visible: bool) -> None:
        self.scene.set_visible(visible)
        self.controls.set_visible(visible)
        self.tour.set_visible(visible)
        self.analysis_folder.visible = visible and self.stability is not None
        for p in self.time_plots:
            p.handle.visible = visible
        self.spectrum.handle.visible = visible
        self.orbit.handle.visible = visible
        self.figures.visible = visible

    def show_values(self, run: Run) -> None:
        self.controls.show(run.values)
        self._t_last = None
        self._offer_values(run)

    def publish(self, run: Run, settings: ViewSettings) -> None:
        self._feed_analysis(run)
        sim, buf = run.sim, run.buffer
        if sim is None or buf is None or len(buf) == 0:
            return
        self._frame += 1
        dt = sim.dt_s
        w = buf.latest(int(round(max(settings.window_s, self.spectrum.seconds) / dt)))
        t_now = float(w["t_s"][-1])
        if self._t_last is not None:   # slowed visual spin, in simulated time
            self._angle += 2 * math.pi * run.values["speed_hz"] / self.scene.g.spin_slowdown * (t_now - self._t_last)
            self._angle %= 2 * math.pi
        self._t_last = t_now
        status = sim.status()
        self.scene.exaggeration = settings.exaggeration or self.scene.default_exaggeration
        self.scene.update(BearingFrame(float(w["x_um"][-1]), float(w["y_um"][-1]), float(w["ix_A"][-1]),
                                       float(w["iy_A"][-1]), self._angle, bool(status.get("touchdown"))))
        n_win = int(round(settings.window_s / dt))
        tw = {k: v[-n_win:] for k, v in w.items()}
        for p in self.time_plots:
            p.set_window(settings.window_s)
            p.update(tw)
        self.spectrum.update(w, dt)
        if self._frame % 3 == 0:
            self.orbit.update(tw["x_um"], tw["y_um"])
            self.scene.orbit.update(tw["x_um"], tw["y_um"], self.scene.exaggeration)   # 3D inset
        if self._frame % 6 == 0:
            self.figures.content = self._figures(w, dt, status)

    def _figures(self, w: dict, dt: float, status: dict) -> str:
        n = int(round(self.FIGURE_WINDOW_S / dt))
        ix, x, y = w["ix_A"][-n:], w["x_um"][-n:], w["y_um"][-n:]
        flags = []
        if status.get("cg_active"):
            flags.append("C_g on")
        if status.get("rc_active"):
            flags.append(f"RC on (delay {status.get('rc_delay_samples', float('nan')):.2f} samples)")
        if status.get("saturated"):
            flags.append("**amplifier saturated**")
        return (
            f"**Last {self.FIGURE_WINDOW_S * 1000:.0f} ms** (maglev_core.metrics, as the CLI report)\n\n"
            f"| | |\n|---|---|\n"
            f"| i_x DC | {_fmt(metrics.dc(ix), 'A')} |\n"
            f"| i_x p-p | {_fmt(metrics.peak_to_peak(ix), 'A')} |\n"
            f"| i_x RMS | {_fmt(metrics.rms(ix), 'A')} |\n"
            f"| supply current | {_fmt(metrics.dc(w['supply_A'][-n:]), 'A')} |\n"
            f"| supply power | {_fmt(metrics.dc(w['power_W'][-n:]), 'W')} |\n"
            f"| offset x / y | {_fmt(metrics.dc(x), 'µm')} / {_fmt(metrics.dc(y), 'µm')} |\n"
            f"| orbit p-p x | {_fmt(metrics.peak_to_peak(x), 'µm')} |\n\n"
            + (" · ".join(flags) or "PID only")
        )


def group_folder(controls: ParamControls, group: str) -> Any:
    """The folder of one parameter group (ParamControls makes one per group that has inputs)."""
    shown = [g for g, ps in controls.space.groups().items() if any(p.name not in SCENARIO_ONLY for p in ps)]
    return controls.folders[shown.index(group)]


def _action_row(gui: viser.GuiApi, run: Run, requests: Requests) -> list[Any]:
    labels = {"step": "set-point step (lift-off)", "push": "push (≈ 0.2 mm)"}
    return action_buttons(gui, run.system.name, run.system.Simulator.actions, requests, labels)


__all__ = ["BearingView", "Tabs", "ViewSettings", "_action_row", "group_folder", "np"]
