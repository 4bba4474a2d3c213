"""The whole rotor's view (issue 12): the tilting rotor in 3D, an orbit per bearing, the four
channels' currents and displacements, the power, the live Campbell panel, the controls of the
rotor's SPACE (gimbal rate, cross-feedback and its gains among them) and its tour.

Parameters the rotor does not run here are shown disabled with the reason
(:data:`maglev_core.rotor.params.NOT_RUN`, and the run-up, which runs from the CLI).
"""

from __future__ import annotations

from typing import Any

import viser

from maglev_core.bearing import params as BP
from maglev_core.rotor import params as RP
from maglev_core.rotor.figures import live_metrics
from maglev_core.rotor.scenario import CHANNELS

from . import tours
from .panels import Requests, tour_in_controls
from .orbit_chart import OrbitScope
from .plots import Series, TimePlot, TimePlotSpec
from .scene_rotor import RotorFrame, RotorScene
from .sim_thread import Run
from .view_base import MachineView, SaturationWatch, Tabs, ViewSettings, _fmt, _status_flags

#: what the dashboard does not run of the rotor's SPACE, and why (the model's own list first)
RUNUP_WHY = ("the run-up runs from the command line (maglev simulate xu2017-rotor --set scenario=run-up); "
             "the dashboard runs the rotor at the set speed")
CG_GUARD_WHY = ("the C_g guard is the steady scenario's (maglev simulate xu2017-rotor: C_g held off near the "
                "cylindrical resonance); the dashboard runs C_g as switched")
UNAVAILABLE = {**RP.NOT_RUN, **{p.name: RUNUP_WHY for p in RP.SPACE if p.group == RP.RUNUP},
               "rc_fade_s": RUNUP_WHY, "cg_guard_clearance_fraction": CG_GUARD_WHY}
COLORS = ("#1971c2", "#e8590c", "#2f9e44", "#9c36b5")


class RotorView(MachineView):
    name = "rotor"
    FIGURE_WINDOW_S = 0.05   # as the bearing's (and the CLI report's) windows

    def __init__(self, server: viser.ViserServer, tabs: Tabs, run: Run, requests: Requests):
        self.saturation = SaturationWatch()   # the figures' "at its current limit", while it lasts
        gui = self._begin(server, RotorScene, run)
        values = run.values
        with tabs.controls:
            self.controls = self._param_controls(run, requests, expand=(RP.CROSS, RP.GIMBAL, BP.DISTURBANCE),
                                                 unavailable=UNAVAILABLE)
            self.tour = tour_in_controls(gui, tours.ROTOR, self.controls, requests, "rotor")
        with tabs.plots:
            self.figures = gui.add_markdown("*waiting for data*")
            #: the live Campbell panel (filled by attach_analysis)
            self.analysis_folder = gui.add_folder("Campbell diagram (linear analysis)", expand_by_default=True,
                                                  visible=False)
            #: in presentation mode the Campbell panel (text and picture, taller than the screen)
            #: goes below the charts with the figures, so the charts are in view
            self.present_below = (self.analysis_folder,)
            available = self._channels(run)
            self.time_plots = [
                TimePlot(gui, TimePlotSpec("Coil currents [A]", tuple(
                    Series(f"i_{c}_A", f"i {c[0].upper()}-{c[1]} [A]", col) for c, col in zip(CHANNELS, COLORS))),
                         available),
                TimePlot(gui, TimePlotSpec("Displacement at bearings A and B [µm]", tuple(
                    Series(f"{c[1]}_{c[0]}_um", f"{c[1]} {c[0].upper()} [µm]", col) for c, col in zip(CHANNELS, COLORS))),
                         available),
                TimePlot(gui, TimePlotSpec("Supply power [W]", (Series("power_W", "P [W]", "#2f9e44"),)), available),
            ]
            #: the orbits after the time charts, as the bearing's (in presentation mode two time
            #: charts are in view at 1280×720, an orbit is as tall as the screen)
            limit = 1.2 * float(values["clearance_um"])
            self.orbits = {end: OrbitScope(gui, limit, title=f"Orbit at bearing {end}") for end in "AB"}
            self.orbit_charts = list(self.orbits.values())

    def attach_analysis(self, worker: Any) -> None:
        """The live Campbell panel in its folder (main thread, before the sim thread starts)."""
        from .campbell_panel import CampbellPanel

        self._attach_panel(CampbellPanel(self._gui, self.analysis_folder, worker))

    def set_visible(self, visible: bool) -> None:
        super().set_visible(visible)
        for o in self.orbits.values():
            o.handle.visible = visible

    def publish(self, run: Run, settings: ViewSettings) -> None:
        f = self._frame(run, settings, self.FIGURE_WINDOW_S)
        if f is None:
            return
        w, tw = f.w, f.tw
        self._guard_rc(run, f.sim)
        angle = self._spin(run.values["speed_hz"], float(w["t_s"][-1]))
        self.scene.update(RotorFrame(*(float(w[k][-1]) for k in ("x_a_um", "y_a_um", "x_b_um", "y_b_um")),
                                     tuple(float(w[f"i_{c}_A"][-1]) for c in CHANNELS), angle,
                                     self._touching(f)))
        self._plot(tw, settings)
        if self._frames % 3 == 0:
            for end, o in self.orbits.items():
                o.update(tw[f"x_{end.lower()}_um"], tw[f"y_{end.lower()}_um"])
            self.scene.update_orbits(tw)
        if self._frames % 6 == 0:
            self.figures.content = self._figures(w, f.dt, f.sim.status(), run.values)

    def _guard_rc(self, run: Run, sim: Any) -> None:
        """The RC guard of the CLI scenarios (rotor.rc_guard), decided in the analysis process with
        the Campbell diagram: outside its stable band RC is held off (``Simulator.hold_rc``, queued;
        the status line carries the reason), released when the values bring it back inside."""
        if self.stability is None or not hasattr(sim, "hold_rc"):
            return
        from .campbell_panel import rc_decision

        known, reason = rc_decision(self.stability, run.values)
        if known and reason != sim.status().get("rc_held_off"):
            sim.hold_rc(reason)

    def _figures(self, w: dict, dt: float, status: dict, values: dict) -> str:
        m = live_metrics(w, values, dt, self.FIGURE_WINDOW_S)
        rows = [f"| {c[0].upper()}-{c[1]} current DC / p-p | {_fmt(dc, 'A')} / {_fmt(pp, 'A')} |"
                for c, (dc, pp) in m["current_A"].items()]
        rows += [f"| offset at {e} x / y | {_fmt(x, 'µm')} / {_fmt(y, 'µm')} |" for e, (x, y) in m["offset_um"].items()]
        tilt = m["tilt_urad"]
        rows += [f"| tilt x / y (mean) | {_fmt(tilt[0], 'µrad')} / {_fmt(tilt[1], 'µrad')} |",
                 f"| supply current | {_fmt(m['supply_current_A'], 'A')} |",
                 f"| supply power | {_fmt(m['power_W'], 'W')} |"]
        cross = (f"cross-feedback c_v = {values['cross_velocity_gain']:g}",) if values.get("enable_cross") else ()
        return (f"**Last {self.FIGURE_WINDOW_S * 1000:.0f} ms**, whole rotor (tilt = "
                f"(B − A)/(z_B − z_A))\n\n| | |\n|---|---|\n" + "\n".join(rows) + "\n\n"
                + _status_flags(status, *cross, saturating=self.saturation(status)))


__all__ = ["RotorView", "UNAVAILABLE"]
