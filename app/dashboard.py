"""The page: shared controls, one view per machine, and the sim thread that drives them.

:class:`Dashboard` builds the shared GUI and the first machine's view on the calling thread,
then starts :class:`~app.sim_thread.SimThread`; from then on only that thread writes handles,
through the dashboard's :class:`~app.sim_thread.Page` methods (``render``, ``changed``,
``view``) -- it also builds another machine's view when that machine is first shown
(:meth:`Dashboard.machine_view`). GUI callbacks only queue named requests
(:mod:`app.request_queue`); nothing here calls the sim thread.
"""

from __future__ import annotations

import math
import textwrap
from typing import Any

import viser

from maglev_core.presets import load_preset
from maglev_core.setup_file import csv_header, preset_toml
from maglev_core.systems import MODULES, get_system
from maglev_core.table.params import MISMATCH as TP_MISMATCH

from . import message_gate, motion_export
from .analysis_worker import AnalysisWorker
from .bode_panel import BodePanel
from .event_banner import EventBanner
from .chart_png import ChartPngExporter
from .export import CsvExporter
from .motion_export import MotionExporter
from .report_job import ReportExporter
from .timeline_panel import CHARTS as TIMELINE_CHARTS
from .timeline_panel import WINDOW_S as TIMELINE_WINDOW_S
from .timeline_panel import TabTimelines
from .geometry import CAMERAS, DEFAULT_CAMERA
from .labels import chip
from .map_panel import MapPanel
from .panels import RunControls, group_folder, window_label
from .payload_note import PayloadNote
from .preset_catalog import REFERENCE, PresetCatalog
from .presentation import Presentation, build_plot_panel
from .reference import ReferenceControls
from .request_queue import Kind, Request, RequestQueue
from .setup_panel import SetupControls
from .sim_thread import Event, Happened, Run, SimState, SimThread
from .startup import PageHead, page_head
from .text import MAX_SHOWN_CHARS, literal
from .validation import ClientValueGuard
from .view_base import MachineView, Tabs, ViewSettings
from .view_rotor import RotorView
from .view_table import TableView
from .views import BearingView

#: the view class of each machine (a new machine adds its view here)
VIEWS: dict[str, type[MachineView]] = {"bearing": BearingView, "table": TableView, "rotor": RotorView}
#: time plots: 10 revolutions of the rotor at 200 Hz; a step response of the table
DEFAULT_WINDOW_S = {"bearing": 0.05, "table": 1.0, "rotor": 0.05}


def available_systems() -> tuple[dict[str, Any], dict[str, str]]:
    """Systems whose model imports and has a view; and the reason for each one left out."""
    systems, missing = {}, {}
    for name in MODULES:
        if name not in VIEWS:
            missing[name] = "no dashboard view"
            continue
        try:
            system = get_system(name)
            system.Simulator  # noqa: B018 - import check
            load_preset(REFERENCE[name])
            systems[name] = system
        except Exception as exc:  # noqa: BLE001 - reported on the page
            missing[name] = f"{type(exc).__name__}: {exc}"
    return systems, missing


class Dashboard:
    def __init__(self, server: viser.ViserServer, preset: str | None = None, start: bool = True,
                 systems: dict[str, Any] | None = None, head: PageHead | None = None, present: bool = False,
                 map_prestart_s: float | None = None):
        self.server = server
        #: the parameter map's processes start this long after the bearing is first shown (None:
        #: at its first map; app/map_panel.py MapPanel.prestart_s)
        self.map_prestart_s = map_prestart_s
        #: theme, title and status line: already on the page when the server started (startup.py)
        self.head = head if head is not None else page_head(server, dark=present)
        if systems is None:
            systems, self.missing = available_systems()
        else:
            self.missing = {}
        first = load_preset(preset or "xu2017")
        if first.system not in systems:
            raise RuntimeError(f"preset {first.name}: machine {first.system!r} is not available "
                               f"({self.missing.get(first.system, 'unknown')})")
        #: the presets a client may load (any other name a client sends is refused), and the
        #: preset each machine's values started from
        self.presets = PresetCatalog(systems, first, command_line=preset)
        #: every value a client sends is checked here before viser or the simulation sees it
        self.guard = ClientValueGuard(server)
        server.gui.value_guard = self.guard   # type: ignore[attr-defined] - read by ParamControls
        self.runs = {name: Run(system, dict(load_preset(REFERENCE[name]).values)) for name, system in systems.items()}
        self.runs[first.system].replace_values(first.values)
        # only the first machine's simulator now (its numba kernels load at start-up); the
        # other one is built when it is first shown (SimThread._switch): a faster start
        self.runs[first.system].rebuild()
        self.settings = {name: ViewSettings(window_s=DEFAULT_WINDOW_S.get(name, 0.2)) for name in systems}
        self.exporter = CsvExporter(server)
        self.last_setup: tuple[str, bytes] | None = None
        self._camera: tuple | None = None     # the camera last pointed (_point_camera)
        #: linear analysis (issue 5) in its own threads + processes; python-control is imported there
        self.analysis = AnalysisWorker()
        #: each tab's own look back over the last minute (issue 27; app/timeline_panel.py)
        self.timelines = TabTimelines(server, guard_factory=lambda gui: ClientValueGuard(server, gui),
                                      on_motion=self._motion_export, on_png=self._png_export)
        #: the 3D motion's and the charts' downloads (issue 27; app/motion_export.py, app/chart_png.py)
        self.motion_exporter = MotionExporter(server)
        self.png_exporter = ChartPngExporter(server)
        #: the standards report (issue 27), made in the analysis child and sent like the CSV
        self.reporter = ReportExporter(server, self.analysis)
        #: the one way GUI callbacks reach the simulation
        self.requests = RequestQueue({name: system.space for name, system in systems.items()})
        self.sim = SimThread(server, self.runs, first.system, self, self.requests, self.presets,
                             analyse=self.analysis.submit)

        gui = server.gui
        self.status = self.head.status
        self.error = gui.add_markdown("", visible=False)
        if self.missing:
            gui.add_markdown("Not available: " + "; ".join(f"{k} ({v})" for k, v in self.missing.items()))
        self.controls = RunControls.build(gui, list(systems), first.system, self.presets.of_system[first.system],
                                          self.presets.current[first.system], self.requests, exaggeration=20.0)
        self.setup = SetupControls(gui, self.requests, systems=tuple(systems), gate=message_gate.install(server))
        # the plots in their own panel (widened in presentation mode); its second tab: Bode / ISO
        self.plot_panel, plots_tab, self.bode_tab, self.map_tab = build_plot_panel(server)
        self.presentation = Presentation.build(server, self.plot_panel, plots_tab, self.requests, present,
                                               self.head.dark)
        with plots_tab:    # compare runs: hold / clear a reference (above the figures and charts)
            self.reference = ReferenceControls(gui, self.requests)
        self.presentation.register([], [self.reference.text])   # held figures below the charts too
        tab_group = gui.add_tab_group()
        self._tabs = Tabs(tab_group.add_tab("controls"), plots_tab, None)   # the tour is at the top of the controls tab
        #: the views built so far: the first machine's now, another one when it is first shown
        #: (:meth:`machine_view`; building all three at start cost ~0.1 s of the start-up's CPU)
        self.views: dict[str, MachineView] = {}
        #: touchdown / saturation episodes, about the present (issue 8)
        self.banners = {name: EventBanner(name) for name in systems}
        #: beside the table's payload slider: what the magnets can lift (maglev_core.table.payload)
        self.payload_note: PayloadNote | None = None
        #: the "Bode / ISO" tab (bearing loop), computed in the analysis child like the badge
        self.bode = BodePanel(gui, self.bode_tab, self.analysis) if "bearing" in systems else None
        if self.bode is not None:
            self.presentation.register([self.bode], [])
        #: a 25 × 25 map of two parameters around the current values (issue 13), in its own
        #: process and its own tab of the plots panel; built with the bearing's view
        self.map: MapPanel | None = None
        self.machine_view(first.system)
        if present:
            self.presentation.apply(True)
        self._show_system(first.system)
        self._handlers = {
            Kind.EXPORT: self._export, Kind.DOWNLOAD_SETUP: self._download_setup, Kind.REPORT: self._report,
            Kind.EXAGGERATION: lambda r, st: setattr(self.settings[st.active], "exaggeration", float(r.value)),
            Kind.WINDOW: lambda r, st: setattr(self.settings[st.active], "window_s", float(r.value)),
            Kind.HOLD: lambda r, st: self.reference.hold(st.active, self.views[st.active], st.run.sim.t_s),
            Kind.CLEAR_REFERENCE: lambda r, st: self.reference.clear(st.active, self.views[st.active]),
            Kind.PRESENT: lambda r, st: self.presentation.apply(bool(r.value)),
            Kind.DARK: lambda r, st: self.presentation.set_dark(bool(r.value)),
        }
        if start:
            self.analysis.start()
            self.sim.start()

    def stop(self) -> None:
        self.sim.stop()
        self.analysis.stop()
        if self.map is not None:
            self.map.stop()
        self.exporter.stop()
        self.motion_exporter.stop()
        self.png_exporter.stop()
        self.reporter.stop()

    # -- Page (sim thread) ------------------------------------------------------------------
    def render(self, state: SimState) -> None:
        """Every frame: the active view, the banner, the Bode panel, the payload note, the status."""
        run = state.run
        name = state.active
        self.views[name].publish(run, self.settings[name])
        sim = run.sim
        changed = False
        if sim is not None:   # the banner follows every frame; a change is shown at once
            banner = self.banners[name]
            before = banner.lines(sim.dt_s)
            banner.update(sim.t_s, sim.status(), sim.dt_s)
            after = banner.lines(sim.dt_s)
            changed = after != before or any(k == "now" for k, _ in after)
        self.timelines.update(name, run.timeline, self.views[name].scene)
        if self.bode is not None and state.frames % 3 == 0:
            self.bode.update()
        if self.map is not None and state.frames % 3 == 1:
            self.map.update(run, name)
        if name == "table" and self.payload_note is not None and state.frames % 6 == 0:
            self.payload_note.update(run.values)
        if sim is not None and (changed or state.frames % 6 == 0):
            self.status.content = self._status_text(state)
            if self.presentation.present:
                self.presentation.show_status(self._brief_status(state))

    def changed(self, event: Event, state: SimState) -> None:
        """What the sim thread did: values replaced, machine switched, building, error, action."""
        run, name = event.run, event.run.system.name
        if event.what is Happened.VALUES:
            if name == state.active and name not in self.views:
                self._show_system(name)        # its first simulator is built: its view now
            if name in self.views:             # (another machine's view shows run.values when built)
                self.views[name].show_values(run)
            if name == state.active:
                self.controls.show_presets(self.presets.of_system[name], self.presets.current[name])
                self.setup.follow(name, run.values)
        elif event.what is Happened.SYSTEM:
            self.setup.follow(name, run.values)
            if name in self.views or run.sim is not None:
                self._show_system(name)
            else:   # "building…" goes out first; the view is built with the simulator (VALUES)
                self._hide_views()
                self.controls.system.value = name
        elif event.what is Happened.BUILDING:
            self._show_status(f"**{name}** · building the {name} simulator… (its compiled kernels load once)")
        elif event.what is Happened.ERROR:
            self._show_error(event.detail)
        elif event.what is Happened.ACTION:
            if name in self.views:
                self.views[name].on_action(run, event.detail)
        else:
            raise ValueError(f"unknown event {event.what!r}")

    def view(self, request: Request, state: SimState) -> None:
        """A page-only request (request_queue.PAGE_KINDS)."""
        handler = self._handlers.get(request.kind)
        if handler is None:
            raise ValueError(f"{request.kind!r} is not a page request")
        handler(request, state)

    # -- helpers (sim thread) ---------------------------------------------------------------
    def _show_status(self, text: str) -> None:
        """The status line, on the main panel and (presentation mode) atop the plots panel."""
        self.status.content = text
        self.presentation.show_status(text)

    def _brief_status(self, state: SimState) -> str:
        """The status line's first line and the banner as one line of chips: what the plots
        panel has room for above two charts at 1280×720 (presentation mode)."""
        sim = state.run.sim
        chips = {("now", "touchdown"): "red", ("now", "current limit"): "orange"}
        items = [chip(chips.get((kind, what), "grey"), what.upper()) + f" {when}"
                 for kind, what, when in self.banners[state.run.system.name].brief(sim.dt_s)]
        return self._status_line(state) + ("\n\n" + " &nbsp; ".join(items) if items else "")

    def _status_line(self, state: SimState) -> str:
        run, sim, stats = state.run, state.run.sim, state.stats
        rtf = stats["real_time_factor"]
        what = "running" if state.running else ("stopped by an error" if state.error else "paused")
        return (f"**{run.system.name}** · t = {sim.t_s:.3f} s · {what} · "
                f"{'–' if not math.isfinite(rtf) else f'{rtf:.2f}'}× real time "
                f"(set {state.speed:g}×) · {1 / sim.dt_s / 1000:g} kHz")

    def _status_text(self, state: SimState) -> str:
        run, sim = state.run, state.run.sim
        line = self._status_line(state)
        status = sim.status()
        for kind, text in self.banners[run.system.name].lines(sim.dt_s):
            if text.startswith("in contact"):
                advice = ("with gains that levitate, the rotor lifts off by itself (lift-off logic)"
                          if status.get("liftoff_logic") else "change the gains back")
                line += ("\n\n" + chip("red", "TOUCHDOWN") + f" **Touchdown — {text}**. The run stays "
                         f"bounded (contact model); {advice}, or press **reset**.")
            elif kind == "now":
                line += "\n\n" + chip("orange", "LIMIT") + f" {text[0].upper() + text[1:]}."
            else:
                line += "\n\n" + chip("grey", "EARLIER") + f" {text[0].upper() + text[1:]}."
        if run.pending_reset:
            line += f"\n\nApplies at the next **reset**: {', '.join(sorted(run.pending_reset))}"
        return line

    def machine_view(self, name: str) -> MachineView:
        """The view of machine ``name``, built now if it was not shown before (main thread
        before the sim thread starts; then the sim thread, which writes handles: on a first
        switch right after the machine's first simulator, so "building…" is on the page while
        both are built). Built later, a view's elements get later orders than the rest of the
        page (viser's default order is a process-wide counter), which changes nothing on
        screen: its controls and charts sit in the tabs after the shared elements, as they
        did, and the other machines' are hidden."""
        view = self.views.get(name)
        if view is not None:
            return view
        view = VIEWS[name](self.server, self._tabs, self.runs[name], self.requests)
        self.presentation.register([*view.charts, *view.orbit_charts], [view.figures, *view.present_below])
        view.attach_analysis(self.analysis)
        self.views[name] = view
        if name == "table":
            self.payload_note = PayloadNote(self.server.gui, group_folder(view.controls, TP_MISMATCH),
                                            view.controls.tracks["payload_kg"].slider)   # under box and slider
        if name == "bearing":
            self.map = MapPanel(self.server.gui, self.map_tab, self.views, prestart_s=self.map_prestart_s)
        return view

    def _show_system(self, name: str) -> None:
        self.machine_view(name)
        self._hide_views(but=name)
        self._point_camera(CAMERAS.get(name, DEFAULT_CAMERA))
        self.controls.system.value = name
        self.controls.show_presets(self.presets.of_system[name], self.presets.current[name])
        self.controls.exaggeration.value = round(self.settings[name].exaggeration
                                                 or self.views[name].scene.default_exaggeration)
        self.controls.window.value = window_label(self.settings[name].window_s)
        self.reference.show(name)

    def _hide_views(self, but: str | None = None) -> None:
        """Every built view but ``but``'s hidden (``but``'s shown)."""
        for n, view in self.views.items():
            view.set_visible(n == but)
        if self.map is not None:   # at once, not at the map's next update (it is the bearing's)
            self.map.folder.visible = but == self.map.system

    def _point_camera(self, camera: tuple) -> None:
        """The machine's camera for pages opened from now on and for every open page (a machine
        switch shows a new scene; a camera the user moved is not kept across it)."""
        if camera == self._camera:
            return
        self._camera = camera
        position, look_at = camera
        self.server.initial_camera.position, self.server.initial_camera.look_at = position, look_at
        for client in self.server.get_clients().values():
            client.camera.position, client.camera.look_at = position, look_at

    def _show_error(self, text: str | None) -> None:
        if text is None:
            self.error.visible = False
            return
        tail = textwrap.dedent("\n".join(text.strip().splitlines()[-12:]))
        self.error.content = (chip("red", "ERROR") + " **The simulation stopped with an error** (the server keeps running; "
                              "press **reset** to start again):\n\n" + literal(tail, limit=4 * MAX_SHOWN_CHARS))
        self.error.visible = True

    def _export(self, request: Request, state: SimState) -> None:
        """A snapshot of the recording; app/export.py formats and sends it (off this thread)."""
        client, run = request.value, state.run
        filename = f"{run.system.name}_traces_t{run.sim.t_s:.2f}s.csv"
        header = csv_header(run.system.name, self.presets.current[run.system.name], run.values,
                            note=f"recorded up to t = {run.sim.t_s:.3f} s")
        why = self.exporter.request(client, filename, run.buffer.latest(), header=header)
        if why is not None and client is not None:
            client.add_notification("CSV export not started", why, auto_close_seconds=8.0, color="yellow")

    def _motion_export(self, client: Any, t_end_s: float) -> None:
        """(sim thread) The bearing's frames up to ``t_end_s`` from its timeline; the recording is
        made and sent by ``motion_exporter``'s worker."""
        run = self.runs["bearing"]
        if run.timeline is None or run.sim is None:
            return
        motion = motion_export.frames(run.timeline, t_end_s, float(run.values["speed_hz"]),
                                      self.views["bearing"].scene.g.spin_slowdown)
        if not motion:
            return
        t0, t1 = motion[0]["t_s"], motion[-1]["t_s"]
        filename = f"bearing_motion_t{t0:.2f}-{t1:.2f}s.html"
        title = f"Maglev Lab — bearing, {self.presets.current['bearing']}, t = {t0:.2f} … {t1:.2f} s"
        why = self.motion_exporter.request(client, filename, {"frames": motion, "values": dict(run.values),
                                                               "camera": self._camera}, header=title)
        if why is not None and client is not None:
            client.add_notification("3D recording not started", why, auto_close_seconds=8.0, color="yellow")

    def _png_export(self, client: Any, system: str, t_s: float) -> None:
        """(sim thread) The window the tab's timeline charts show at ``t_s``; drawn and sent by
        ``png_exporter``'s worker."""
        run = self.runs[system]
        if run.timeline is None:
            return
        window, exact = run.timeline.window(t_s, TIMELINE_WINDOW_S)
        filename = f"{system}_charts_t{t_s:.3f}s.png"
        title = f"Maglev Lab — {system}, {self.presets.current[system]}, moment t = {t_s:.5f} s"
        why = self.png_exporter.request(client, filename, {"charts": TIMELINE_CHARTS.get(system, ()), "window": window,
                                                            "t_s": t_s, "exact": exact}, header=title)
        if why is not None and client is not None:
            client.add_notification("chart PNG not started", why, auto_close_seconds=8.0, color="yellow")

    def _report(self, request: Request, state: SimState) -> None:
        """The standards report of the machine shown at its current values (app/report_job.py
        hands it to the analysis child, off this thread)."""
        client, run = request.value, state.run
        preset = self.presets.current[run.system.name]
        base = load_preset(preset).values
        overrides = {k: v for k, v in run.values.items() if base.get(k) != v}
        why = self.reporter.request(client, run.system.name, run.values, preset, overrides)
        if why is not None and client is not None:
            client.add_notification("standards report not started", why, auto_close_seconds=8.0, color="yellow")

    @property
    def last_export(self) -> tuple[str, bytes] | None:
        return self.exporter.last_export

    def _download_setup(self, request: Request, state: SimState) -> None:
        """The active machine's values as a preset file."""
        base = self.presets.current[state.active]
        text = preset_toml(base, state.run.values, load_preset(base).values)
        self.last_setup = (f"{base}-setup.toml", text.encode("utf-8"))
        target = request.value if request.value is not None else self.server
        target.send_file_download(*self.last_setup, save_immediately=True)
