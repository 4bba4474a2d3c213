"""The Hu 2009 table's view: scene, plots (z/α/β, four coil currents, power), step/push
buttons, live step and push figures (maglev_core.metrics, as the scenario report)."""

from __future__ import annotations

import math
import time
from typing import Any

import viser

from maglev_core import metrics
from maglev_core.table import params as TP
from maglev_core.table.scenario import RECOVERY_BAND_MM, push_figures

from . import tours
from .panels import Requests, action_buttons, group_folder, tour_in_controls
from .plots import Series, TimePlot, TimePlotSpec
from .scene_table import TableFrame, TableScene
from .sim_thread import Run
from .view_base import MachineView, Tabs, ViewSettings, _fmt, contact_samples

PUSH_SHOWN_S = 0.6          # wall seconds the push arrow stays visible


class TableView(MachineView):
    name = "table"

    def __init__(self, server: viser.ViserServer, tabs: Tabs, run: Run, requests: Requests):
        gui = self._begin(server, TableScene, run)
        with tabs.controls:
            with gui.add_folder("actions", expand_by_default=True) as self.actions_folder:
                self.buttons = action_buttons(gui, "table", run.system.Simulator.actions, requests,
                                              {"step": "set-point step (lift-off / back)",
                                               "push": "push (force pulse, ≈ 0.2 mm)"})
            self.controls = self._param_controls(run, requests, expand=(TP.CONTROL, TP.GAINS_Z, TP.MISMATCH))
            self.analysis_folder = gui.add_folder(
                "stability (linear analysis) ", expand_by_default=True, visible=False,
                order=group_folder(self.controls, TP.GAINS_P).order + 0.5)
            #: the tour beside the controls it moves (issue 8)
            self.tour = tour_in_controls(gui, tours.TABLE, self.controls, requests, "table",
                                         above=self.actions_folder)
        with tabs.plots:
            self.figures = gui.add_markdown("*press step or push*")
            available = self._channels(run)
            self.time_plots = [
                TimePlot(gui, TimePlotSpec("Heave z [µm]", (Series("z_um", "z [µm]", "#1971c2"),
                                                            Series("ref_um", "set-point [µm]", "#868e96"))),
                         available, window_s=1.0),
                TimePlot(gui, TimePlotSpec("Roll α, pitch β [mrad]", (Series("roll_mrad", "α [mrad]", "#e8590c"),
                                                                      Series("pitch_mrad", "β [mrad]", "#2f9e44"))),
                         available, window_s=1.0),
                TimePlot(gui, TimePlotSpec("Coil currents [A]", tuple(
                    Series(f"i{k}_A", f"i{k} [A]", c) for k, c in
                    zip(range(1, 5), ("#1971c2", "#e8590c", "#2f9e44", "#9c36b5")))), available, window_s=1.0),
                TimePlot(gui, TimePlotSpec("Coil power [W]", (Series("power_W", "P [W]", "#2f9e44"),)),
                         available, window_s=1.0),
            ]
        self._step: tuple[float, float, float] | None = None   # (t, from µm, to µm)
        self._push_t: float | None = None
        self._push_wall = -math.inf

    def attach_analysis(self, worker: Any) -> None:
        """Per-axis stability badge in the analysis folder (main thread, before the sim starts)."""
        from .stability_panel import TableStabilityPanel

        self._attach_panel(TableStabilityPanel(self._gui, self.analysis_folder, worker))

    def set_visible(self, visible: bool) -> None:
        super().set_visible(visible)
        self.actions_folder.visible = visible

    def show_values(self, run: Run) -> None:
        super().show_values(run)
        self._step = self._push_t = None

    def on_action(self, run: Run, action: str) -> None:
        t = run.sim.t_s
        if action == "step":
            # the simulator's own toggle, from its set-point before the queued step applies (not the
            # recording's last sample: right after a reset there is none, and the step read 0 → −500 µm)
            low = run.sim.step_target_m(0.0) * 1e6
            self._step = (t, 0.0, low) if run.sim.status().get("lifted") else (t, low, 0.0)
        elif action == "push":
            self._push_t = t
            self._push_wall = time.monotonic()

    def publish(self, run: Run, settings: ViewSettings) -> None:
        f = self._frame(run, settings)
        if f is None:
            return
        w = f.tw
        status = f.sim.status()
        self.scene.update(TableFrame(float(w["z_um"][-1]), float(w["roll_mrad"][-1]), float(w["pitch_mrad"][-1]),
                                     tuple(float(w[f"i{k}_A"][-1]) for k in range(1, 5)),
                                     self._touching(f),
                                     time.monotonic() - self._push_wall < PUSH_SHOWN_S))
        self._plot(w, settings)
        if self._frames % 6 == 0:
            self.figures.content = self._figures(run.buffer, w, status)

    def _figures(self, buf: Any, w: dict, status: dict) -> str:
        rows = [f"| heave z now | {_fmt(float(w['z_um'][-1]), 'µm')} |",
                f"| coil power (mean) | {_fmt(metrics.dc(w['power_W']), 'W')} |",
                f"| p-p current i1 | {_fmt(metrics.peak_to_peak(w['i1_A']), 'A')} |"]
        full = buf.latest()
        t = full["t_s"]
        step_t = self._step[0] if self._step is not None else None
        if self._step is not None and t.size and t[0] <= step_t:
            t0, y0, y1 = self._step
            sel = since_until(t, t0, self._push_t)    # a later push is not part of the step
            if y1 != y0:
                s = metrics.step_response(t[sel], full["z_um"][sel], t0, y0, y1)
                rows += [f"| step: overshoot | {_fmt(s['overshoot_pct'], '%')} |",
                         f"| step: rise 10–90 % | {_fmt(s['rise_time_s'], 's')} |",
                         f"| step: settling 2 % | {_fmt(s['settling_time_s'], 's')} |",
                         f"| step: steady-state error | {_fmt(s['steady_state_error_pct'], '%')} |"]
        if self._push_t is not None and t.size and t[0] <= self._push_t:
            sel = since_until(t, self._push_t, step_t)   # nor a later step part of the push
            r = push_figures(t[sel], full["z_um"][sel] * 1e-3, full["ref_um"][sel] * 1e-3, self._push_t,
                             (full["roll_mrad"][sel], full["pitch_mrad"][sel]))
            rows += [f"| push: peak | {_fmt(r['peak_mm'], 'mm')} |",
                     f"| push: peak tilt α / β | {_fmt(r['peak_roll_mrad'], 'mrad')} / "
                     f"{_fmt(r['peak_pitch_mrad'], 'mrad')} |",
                     f"| push: recovery (±{RECOVERY_BAND_MM} mm) | {_fmt(r['recovery_time_s'], 's')} |",
                     f"| push: final error | {_fmt(r['final_error_mm'] * 1e3, 'µm')} |"]
        return ("**Live figures** (as `maglev simulate` reports them)\n\n| | |\n|---|---|\n"
                + "\n".join(rows) + where_note(status, self._step, touching_now(w)))


def since_until(t: Any, start: float, later: float | None) -> Any:
    """The samples of one event's figures: from ``start`` until the next event, if one came
    after it (a push after a step would otherwise count as the step's overshoot)."""
    sel = t >= start
    return sel & (t < later) if later is not None and later > start else sel


def touching_now(w: dict) -> bool:
    """Whether the newest sample is in contact with the stops (:func:`contact_samples`; the
    status's ``touchdown`` stays set from the first contact until a reset)."""
    c = contact_samples(w)
    return c.size > 0 and bool(c[-1])


def where_note(status: dict, step: tuple | None, touching: bool) -> str:
    """Below the figures while the table is not at the nominal gap: on its stops (too heavy,
    or the gains cannot hold it), or levitating at the lowered start set-point."""
    if status.get("lifted", True):
        return ""
    if touching:
        return "\n\non its stops (the magnets do not hold it): see *payload* and the gains, then **reset**"
    return ("\n\nlevitating at the lowered set-point, below the nominal gap: press **step** to lift it"
            if step is None else "\n\nback at the lowered set-point: press **step** to lift it again")

__all__ = ["TableView"]
