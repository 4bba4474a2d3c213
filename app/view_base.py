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

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .numbers import fmt
from .panels import ParamControls

#: simulated seconds a contact stays drawn in 3D after its last sample: a touchdown that is over is
#: drawn over (the rings grey again: they stayed red for good when drawn from the status's
#: contact-so-far), and a touch of 0.5 ms, or a rattle of such touches, is seen (one 33 ms frame
#: was not, in a screenshot nor by eye)
CONTACT_SHOWN_S = 0.5


def contact_samples(w: dict) -> np.ndarray:
    """Per sample, whether the machine touches its backup bearings or stops: the ``contact``
    channel (bearing, rotor) or bit 0 of ``flags`` (table). The status's ``touchdown`` is
    contact *so far* (set from the first contact until a reset); what the scene draws is this."""
    if "contact" in w:
        return np.asarray(w["contact"]) > 0
    return (np.asarray(w.get("flags", ()), dtype=np.int64) & 1) == 1


@dataclass
class Tabs:
    controls: Any
    plots: Any
    tour: Any


@dataclass
class ViewSettings:
    exaggeration: float | None = None   # None: the scene's default (real touchdown = drawn contact)
    window_s: float = 0.2


@dataclass
class Frame:
    """What :meth:`MachineView._frame` reads for one published frame."""
    sim: Any        # the simulator (``dt_s``, ``status()``)
    dt: float       # its sample time [s]
    w: dict         # the newest max(plot window, the view's history) of every channel
    tw: dict        # the newest plot window of every channel (what the time plots draw)


def _fmt(x: float, unit: str, digits: int = 3) -> str:
    return fmt(x, unit, digits)   # meaningful digits, 0 below the model's resolution (numbers.py)


def _status_flags(status: dict, *extra: str, saturating: bool = False) -> str:
    """The controller's state under the live figures, from the simulator's ``status()``: C_g
    and RC (with its delay) when active, ``extra`` flags, and ``saturating``: the amplifier
    at its current limit lately (:class:`SaturationWatch`; the simulator's own ``saturated``
    flag stays set from the first such sample until a reset)."""
    flags = []
    if status.get("cg_active"):
        flags.append("C_g on")
    if status.get("rc_active"):
        flags.append(f"RC on (delay {status.get('rc_delay_samples', float('nan')):.2f} samples)")
    flags += [status["rc_held_off"]] if status.get("rc_held_off") else []      # rotor.rc_guard's reason
    flags += extra
    if saturating:
        flags.append("**amplifier at its current limit**")
    return " · ".join(flags) or "PID only"


class SaturationWatch:
    """Whether the amplifier was at its current limit since the last look, from the status's
    ``saturated_samples`` (a count since the last reset): the figures say so while it happens,
    not for the rest of the run after one saturated sample."""

    def __init__(self) -> None:
        self._count: int | None = None

    def __call__(self, status: dict) -> bool:
        n = status.get("saturated_samples")
        if n is None:
            return bool(status.get("saturated"))
        grew = n > 0 if self._count is None or n < self._count else n > self._count   # (a reset lowers it)
        self._count = n
        return grew


def relayout_aspect(aspect: float) -> float:
    """A chart's aspect changed by 1e-4 (alternately up and back), so the page resizes it."""
    base = round(aspect, 3)
    return base * (1 + 1e-4) if aspect == base else base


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
    orbit_charts: tuple = ()          # app.orbit_chart.OrbitScope: presentation mode restyles them too
    analysis_folder: Any = None       # where attach_analysis puts the stability panel
    present_below: tuple = ()         # plots-tab elements that presentation mode moves below the charts
    stability: Any = None             # the stability panel (update(values) every frame)
    track_bands: Any = None           # app.stability_panel.TrackBands, with the stability panel
    _frames = 0                       # frames published (figures and orbits every few)
    _relayout_at: tuple = ()          # frames at which every held chart is resized once (relayout_charts)
    #: frames after a hold / clear at which the charts are resized again (see relayout_charts)
    RELAYOUT_FRAMES = (3, 15, 60)
    _angle = 0.0                      # the drawn spin angle [rad]
    _contact_t: float | None = None   # simulated time of the last contact sample seen (_touching)
    _t_last: float | None = None      # simulated time of the last spin step (None: start again)

    def _begin(self, server: Any, scene_class: Any, run: Any) -> Any:
        """The start of every ``__init__``: the scene of ``run.values``; the GUI (returned)."""
        self._gui = server.gui
        self.scene = scene_class(server, run.values)
        return self._gui

    def _param_controls(self, run: Any, requests: Any, **kwargs: Any) -> ParamControls:
        """The controls of the machine's SPACE at ``run.values`` (:class:`ParamControls`)."""
        return ParamControls(self._gui, run.system.space, run.values, requests, **kwargs)

    @staticmethod
    def _channels(run: Any) -> set[str]:
        """The simulator's trace channels (a time plot draws the series it has)."""
        return {c.name for c in run.system.Simulator.channels}

    @property
    def charts(self) -> list:
        """Every chart of the view (time plots, then the spectrum if any): presentation mode
        restyles them, "hold as reference" freezes them."""
        return [*self.time_plots, *([self.spectrum] if self.spectrum is not None else [])]

    def relayout_charts(self) -> None:
        """After "hold as reference" or "clear reference" changed the charts' series: resize every
        chart a few frames later, and again twice. viser's uPlot component sometimes (≈ 1 change in
        10, seen at 1280×720 in both modes) leaves a chart drawn at its legend's width, 40–80 px,
        after a series change; uPlot thinks it is full width, and a resize (a new aspect) redraws
        it. The resize is a 1e-4 change of the aspect, not visible."""
        self._relayout_at = tuple(self._frames + k for k in self.RELAYOUT_FRAMES)

    def attach_analysis(self, worker: Any) -> None:
        """Main thread, before the sim thread starts: build the stability panel on ``worker``
        in :attr:`analysis_folder` (see :meth:`_attach_panel`)."""
        raise NotImplementedError

    def _attach_panel(self, panel: Any) -> None:
        from .stability_panel import TrackBands

        self.stability = panel
        #: the stable range of each gain and the speed on its slider (issue 21)
        self.track_bands = TrackBands(self._gui, panel.worker, self.name, self.controls)
        self.analysis_folder.visible = self.controls.folders[0].visible

    def publish(self, run: Any, settings: ViewSettings) -> None:
        """Sim thread, every frame: scene, charts, figures, stability panel."""
        raise NotImplementedError

    def show_values(self, run: Any) -> None:
        """Sim thread, after a reset or a preset: the controls show ``run.values``; a held
        spectrum scale starts again, and so does the spin angle's clock."""
        self.controls.show(run.values)
        if self.spectrum is not None:
            self.spectrum.reset_scale()
        self._t_last = None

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
            self.track_bands.update(values)

    def _frame(self, run: Any, settings: ViewSettings, history_s: float = 0.0) -> Frame | None:
        """The start of every :meth:`publish`: the stability panel, then (None before the first
        samples) the frame's windows of the trace buffer — ``history_s`` is how much more than
        the plot window the view reads (a spectrum, the figures) — and the scene's exaggeration."""
        self._update_stability(run.values)
        sim, buf = run.sim, run.buffer
        if sim is None or buf is None or len(buf) == 0:
            return None
        self._frames += 1
        if self._frames in self._relayout_at:
            for c in self.charts:
                c.handle.aspect = relayout_aspect(c.handle.aspect)
        dt = sim.dt_s
        w = buf.latest(int(round(max(settings.window_s, history_s) / dt)))
        n_win = int(round(settings.window_s / dt))
        self.scene.exaggeration = settings.exaggeration or self.scene.default_exaggeration
        return Frame(sim, dt, w, {k: v[-n_win:] for k, v in w.items()})

    def _touching(self, f: Frame) -> bool:
        """Whether the scene draws the machine in contact: a contact sample within the last
        :data:`CONTACT_SHOWN_S` of simulated time (:func:`contact_samples` of the frame's window,
        which spans more than the time since the last frame at real time)."""
        t = f.w["t_s"]
        hit = np.flatnonzero(contact_samples(f.w))
        now = float(t[-1])
        if hit.size:
            self._contact_t = float(t[hit[-1]])
        elif self._contact_t is not None and self._contact_t > now:   # a reset started time again
            self._contact_t = None
        return self._contact_t is not None and now - self._contact_t <= CONTACT_SHOWN_S

    def _spin(self, speed_hz: float, t_now: float) -> float:
        """The drawn rotor angle at simulated time ``t_now``: the spin slowed down by the
        scene's ``g.spin_slowdown``, advanced in simulated time (so it stops with the run)."""
        if self._t_last is not None:
            self._angle += 2 * math.pi * speed_hz / self.scene.g.spin_slowdown * (t_now - self._t_last)
            self._angle %= 2 * math.pi
        self._t_last = t_now
        return self._angle

    def _plot(self, tw: dict, settings: ViewSettings) -> None:
        """Every time plot over the plot window."""
        for p in self.time_plots:
            p.set_window(settings.window_s)
            p.update(tw)


__all__ = ["CONTACT_SHOWN_S", "Frame", "contact_samples", "MachineView", "Tabs", "ViewSettings"]
