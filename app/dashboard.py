"""The page: shared controls, one view per machine, and the sim thread that drives them.

:class:`Dashboard` builds every GUI and scene handle on the calling thread, then starts
:class:`~app.sim_thread.SimThread`; from then on only that thread writes handles. It also
implements the thread's :class:`~app.sim_thread.Publisher` interface.
"""

from __future__ import annotations

import math
import textwrap
from typing import Any

import viser

from maglev_core.presets import load_preset, preset_names
from maglev_core.setup_file import csv_header, preset_toml
from maglev_core.systems import MODULES, get_system

from .analysis_worker import AnalysisWorker
from .geometry import DEFAULT_CAMERA
from .event_banner import EventBanner
from .labels import chip
from .bode_panel import BodePanel
from .payload_note import PayloadNote
from .reference import ReferenceControls
from .setup_panel import SetupControls
from .presentation import Presentation, build_plot_panel
from .startup import PageHead, page_head
from .panels import RunControls, window_label
from .sim_thread import Run, SimThread
from .export import CsvExporter
from .validation import ClientValueGuard
from .views import BearingView, Tabs, ViewSettings, group_folder

#: the paper's values of each machine ("reset to paper values")
REFERENCE = {"bearing": "xu2017", "table": "hu2009"}
VIEWS: dict[str, type] = {"bearing": BearingView}
#: time plots: 10 revolutions of the rotor at 200 Hz; a step response of the table
DEFAULT_WINDOW_S = {"bearing": 0.05, "table": 1.0}

try:  # the table view needs the table model (issue 3)
    from .view_table import TableView
    VIEWS["table"] = TableView
except ImportError:  # pragma: no cover - only while the table model is missing
    pass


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
                 systems: dict[str, Any] | None = None, head: PageHead | None = None, present: bool = False):
        self.server = server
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
        #: the presets a client may load: the shipped ones, and a file named on the command line
        #: (label -> what load_preset reads); any other name a client sends is refused
        self.preset_sources = {n: n for n in preset_names() if self._system_of(n) in systems}
        first_label = first.name
        if preset is not None and str(preset).endswith(".toml"):
            first_label = str(preset)
            self.preset_sources[first_label] = str(preset)
        self.presets = list(self.preset_sources)
        #: the preset list shows the active machine's presets only
        self.presets_of = {name: [n for n in self.presets if self._system_of(n) == name] for name in systems}
        self.preset_of = {name: REFERENCE[name] for name in systems}
        self.preset_of[first.system] = first_label
        #: every value a client sends is checked here before viser or the simulation sees it
        self.guard = ClientValueGuard(server)
        server.gui.value_guard = self.guard   # type: ignore[attr-defined] - read by ParamControls
        self.runs = {name: Run(system, dict(load_preset(REFERENCE[name]).values)) for name, system in systems.items()}
        self.runs[first.system].values = dict(first.values)
        # only the first machine's simulator now (its numba kernels load at start-up); the
        # other one is built when it is first shown (SimThread._switch): a faster start
        self.runs[first.system].rebuild()
        self.settings = {name: ViewSettings(window_s=DEFAULT_WINDOW_S.get(name, 0.2)) for name in systems}
        self.exporter = CsvExporter(server)
        self.last_setup: tuple[str, bytes] | None = None

        self.sim = SimThread(server, self.runs, first.system, self)
        gui = server.gui
        self.status = self.head.status
        self.error = gui.add_markdown("", visible=False)
        if self.missing:
            gui.add_markdown("Not available: " + "; ".join(f"{k} ({v})" for k, v in self.missing.items()))
        self.controls = RunControls.build(gui, list(systems), first.system, self.presets_of[first.system],
                                          first_label, self.sim,
                                          exaggeration=20.0)
        self.setup = SetupControls(gui, self.sim)
        # the plots in their own panel (widened in presentation mode); its second tab: Bode / ISO
        self.plot_panel, plots_tab, self.bode_tab = build_plot_panel(server)
        self.presentation = Presentation.build(server, self.plot_panel, plots_tab, self.sim, present, self.head.dark)
        with plots_tab:    # compare runs: hold / clear a reference (above the figures and charts)
            self.reference = ReferenceControls(gui, self.sim)
        tab_group = gui.add_tab_group()
        tabs = Tabs(tab_group.add_tab("controls"), plots_tab, None)   # the tour is at the top of the controls tab
        self.views = {name: VIEWS[name](server, tabs, self.runs[name], self.sim) for name in systems}
        for view in self.views.values():
            charts = [*view.time_plots, *([view.spectrum] if hasattr(view, "spectrum") else [])]
            self.presentation.register(charts, [view.figures])
        #: touchdown / saturation episodes, about the present (issue 8)
        self.banners = {name: EventBanner() for name in systems}
        #: linear analysis (issue 5) in its own thread + process; python-control is imported there
        self.analysis = AnalysisWorker()
        for view in self.views.values():
            view.attach_analysis(self.analysis)
        #: beside the table's payload slider: what the magnets can lift (maglev_core.table.payload)
        self.payload_note = None
        if "table" in self.views:
            tv = self.views["table"]
            self.payload_note = PayloadNote(gui, group_folder(tv.controls, "mismatch & payload"),
                                            tv.controls.handles["payload_kg"])
        #: the "Bode / ISO" tab (bearing loop), computed in the analysis child like the badge
        self.bode = BodePanel(gui, self.bode_tab, self.analysis) if "bearing" in systems else None
        if self.bode is not None:
            self.presentation.register([self.bode], [])
        if present:
            self.presentation.apply(True)
        self.controls.exaggeration.value = round(self.views[first.system].scene.default_exaggeration)
        server.initial_camera.position, server.initial_camera.look_at = DEFAULT_CAMERA
        self.show_system(first.system)
        if start:
            self.analysis.start()
            self.sim.start()

    @staticmethod
    def _system_of(name: str) -> str | None:
        try:
            return load_preset(name).system
        except Exception:  # noqa: BLE001 - a broken preset is simply not offered
            return None

    def stop(self) -> None:
        self.sim.stop()
        self.analysis.stop()
        self.exporter.stop()

    # -- Publisher (sim thread) -------------------------------------------------------------
    def publish(self, run: Run, stats: dict) -> None:
        name = run.system.name
        self.views[name].publish(run, self.settings[name])
        sim = run.sim
        changed = False
        if sim is not None:   # the banner follows every frame; a change is shown at once
            banner = self.banners.setdefault(name, EventBanner())
            before = banner.lines(sim.dt_s)
            banner.update(sim.t_s, sim.status(), sim.dt_s)
            after = banner.lines(sim.dt_s)
            changed = after != before or any(k == "now" for k, _ in after)
        if self.bode is not None and self.sim.frames % 3 == 0:
            self.bode.update()
        if name == "table" and self.payload_note is not None and self.sim.frames % 6 == 0:
            self.payload_note.update(run.values)
        if changed or self.sim.frames % 6 == 0:
            self.status.content = self._status_text(run, stats)

    def _status_text(self, run: Run, stats: dict) -> str:
        sim = run.sim
        rtf = stats["real_time_factor"]
        state = "running" if stats["running"] else ("stopped by an error" if self.sim.error else "paused")
        line = (f"**{run.system.name}** · t = {sim.t_s:.3f} s · {state} · "
                f"{'–' if not math.isfinite(rtf) else f'{rtf:.2f}'}× real time "
                f"(set {self.sim.speed:g}×) · {1 / sim.dt_s / 1000:g} kHz")
        status = sim.status()
        banner = self.banners.setdefault(run.system.name, EventBanner())
        for kind, text in banner.lines(sim.dt_s):
            if text.startswith("in contact"):
                advice = ("with gains that levitate, the rotor lifts off by itself (lift-off logic)"
                          if status.get("liftoff_logic") else "change the gains back")
                line += ("\n\n" + chip("red", "TOUCHDOWN") + f" **Touchdown — {text}**. The run stays "
                         f"bounded (contact model); {advice}, or press **reset**.")
            elif text.startswith("touched down"):
                line += "\n\n" + chip("grey", "EARLIER") + f" Touchdown earlier: {text}."
            elif kind == "now":
                line += "\n\n" + chip("orange", "LIMIT") + f" {text[0].upper() + text[1:]}."
            else:
                line += "\n\n" + chip("grey", "EARLIER") + f" {text[0].upper() + text[1:]}."
        if run.pending_reset:
            line += f"\n\nApplies at the next **reset**: {', '.join(sorted(run.pending_reset))}"
        return line

    def show_values(self, run: Run) -> None:
        self.views[run.system.name].show_values(run)
        spectrum = getattr(self.views[run.system.name], "spectrum", None)
        if spectrum is not None:
            spectrum.reset_scale()    # the held spectrum scale starts again at a reset / preset
        name = run.system.name
        if name == self.sim.active:
            self.controls.show_presets(self.presets_of.get(name, self.presets), self.preset_of.get(name))

    def on_action(self, run: Run, action: str) -> None:
        self.views[run.system.name].on_action(run, action)

    def building(self, name: str) -> None:
        """Sim thread, before a machine's first simulator is built (sent before the build)."""
        self.status.content = f"**{name}** · building the {name} simulator… (its compiled kernels load once)"

    def show_system(self, name: str) -> None:
        for n, view in self.views.items():
            view.set_visible(n == name)
        self.controls.system.value = name
        self.controls.show_presets(self.presets_of.get(name, self.presets), self.preset_of.get(name))
        if name in self.views:
            self.controls.exaggeration.value = round(self.settings[name].exaggeration
                                                     or self.views[name].scene.default_exaggeration)
            self.controls.window.value = window_label(self.settings[name].window_s)
        self.reference.show(name)

    def show_error(self, text: str | None) -> None:
        if text is None:
            self.error.visible = False
            return
        tail = "\n".join(text.strip().splitlines()[-12:])
        self.error.content = (chip("red", "ERROR") + " **The simulation stopped with an error** (the server keeps running; "
                              "press **reset** to start again):\n\n```\n" + textwrap.dedent(tail) + "\n```")
        self.error.visible = True

    def view_setting(self, kind: str, value: Any) -> None:
        s = self.settings[self.sim.active]
        if kind == "exaggeration":
            s.exaggeration = float(value)
        elif kind == "window":
            s.window_s = float(value)
        elif kind == "hold":
            name = self.sim.active
            self.reference.hold(name, self.views[name], self.runs[name].sim.t_s)
        elif kind == "clear_reference":
            self.reference.clear(self.sim.active, self.views[self.sim.active])
        elif kind == "download_setup":
            self.download_setup(value)
        elif kind == "setup":
            self.apply_setup(value)
        elif kind == "present":
            self.presentation.apply(bool(value))
        elif kind == "dark":
            self.presentation.set_dark(bool(value))

    def export(self, client: Any, run: Run) -> None:
        """Sim thread: a snapshot of the recording; app/export.py formats and sends it."""
        filename = f"{run.system.name}_traces_t{run.sim.t_s:.2f}s.csv"
        header = csv_header(run.system.name, self.preset_of[run.system.name], run.values,
                            note=f"recorded up to t = {run.sim.t_s:.3f} s")
        why = self.exporter.request(client, filename, run.buffer.latest(), header=header)
        if why is not None and client is not None:
            client.add_notification("CSV export not started", why, auto_close_seconds=8.0, color="yellow")

    @property
    def last_export(self) -> tuple[str, bytes] | None:
        return self.exporter.last_export

    def download_setup(self, client: Any) -> None:
        """The active machine's values as a preset file (sim thread)."""
        name = self.sim.active
        base = self.preset_of[name]
        text = preset_toml(base, self.runs[name].values, load_preset(base).values)
        self.last_setup = (f"{base}-setup.toml", text.encode("utf-8"))
        target = client if client is not None else self.server
        target.send_file_download(*self.last_setup, save_immediately=True)

    def apply_setup(self, arg: tuple[Any, str | None]) -> None:
        """An uploaded, validated setup (sim thread): loaded like a preset."""
        preset, base = arg
        if preset.system not in self.runs:
            self.setup.say(f"{chip('red', 'NOT LOADED')} machine {preset.system!r} is not available here")
            return
        self.sim.command("values", (preset.system, dict(preset.values)))
        # a later download is relative to the shipped preset the file was based on
        self.preset_of[preset.system] = base if base in self.presets else REFERENCE[preset.system]

    def load_preset(self, name: str) -> tuple[str | None, dict]:
        """A preset offered in the dropdown; anything else loads nothing."""
        source = self.preset_sources.get(name)
        if source is None:
            return None, {}
        p = load_preset(source)
        self.preset_of[p.system] = name
        return p.system, p.values

    def reference_values(self, system: str) -> dict:
        self.preset_of[system] = REFERENCE[system]
        return load_preset(REFERENCE[system]).values
