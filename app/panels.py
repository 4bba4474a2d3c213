"""Side-panel controls, derived from a system's ``SPACE`` (one definition: same names,
units, ranges and help as the CLI's ``--set`` and ``maglev params``).

Callbacks here never touch a simulator: they hand requests to a :class:`Requests`
sink (the sim thread), which applies them before its next step.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any, Callable, Protocol

import viser

from maglev_core.params import Param, ParamSpace

from .labels import HELP_STYLE, help_line, reason_line
from .request_queue import Kind
from . import number_input
from .tracks import TRACK_CSS, Track, track_check

#: Parameters of the headless scenario only; they mean nothing in a live run.
SCENARIO_ONLY = frozenset({"duration_s"})

SPEEDS = ("0.01×", "0.1×", "0.25×", "0.5×", "1×", "2×", "5×", "10×", "20×")


WINDOWS = ("0.05 s", "0.2 s", "1 s", "2 s")


def window_label(seconds: float) -> str:
    """The plot-window choice nearest to ``seconds``."""
    return min(WINDOWS, key=lambda w: abs(window_seconds(w) - seconds))


def window_seconds(label: str) -> float:
    return float(label.rstrip(" s"))


def speed_factor(label: str) -> float:
    return float(label.rstrip("×"))


class Requests(Protocol):
    """What the panels may ask of the simulation: app.request_queue.RequestQueue."""

    def set_param(self, system: str, name: str, value: Any) -> None: ...
    def trigger(self, system: str, action: str) -> None: ...
    def command(self, kind: Kind | str, value: Any = None) -> None: ...


def hint_text(p: Param) -> str:
    unit = f" Unit: {p.unit}." if p.unit else ""
    when = "" if p.live else " Takes effect at the next Reset."
    return f"{p.help}.{unit} Range {p.range_text()}.{when}".replace("..", ".")


class ParamControls:
    """One input per parameter, in folders by group. ``handles[name]`` is the input (the typed
    number box for a float); ``tracks[name]`` the slider under a float's box (app/tracks.py)."""

    def __init__(self, gui: viser.GuiApi, space: ParamSpace, values: dict, requests: Requests,
                 expand: tuple[str, ...] = (), guard: Any = None, unavailable: dict[str, str] | None = None):
        self.space = space
        #: name -> why this machine does not run it: shown disabled, with the reason as its help line
        self.unavailable = dict(unavailable or {})
        self.handles: dict[str, Any] = {}
        self.tracks: dict[str, Track] = {}
        self.text_numbers: set[str] = set()   # inputs that are text parsed on the server
        self._guard = guard if guard is not None else getattr(gui, "value_guard", None)
        self.folders: list[Any] = []
        self._requests = requests
        self._track_lock = threading.Lock()
        self.style = gui.add_html(TRACK_CSS)   # hides the position box of viser's slider on the tracks
        for group, params in space.groups().items():
            shown = [p for p in params if p.name not in SCENARIO_ONLY]
            if not shown:
                continue
            folder = gui.add_folder(group, expand_by_default=group in expand)
            self.folders.append(folder)
            with folder:
                for p in shown:
                    self.handles[p.name] = self._add(gui, p, values[p.name])
                    if p.name in self.text_numbers and p.on_track:
                        self.tracks[p.name] = self._track(gui, p, values[p.name])
                    if p.name in self.unavailable:
                        self.handles[p.name].disabled = True
                        if p.name in self.tracks:
                            self.tracks[p.name].slider.disabled = True
                        reason_line(gui, self.unavailable[p.name])
                    else:
                        help_line(gui, p, space)   # the help, visible without hovering (labels.py)

    def _add(self, gui: viser.GuiApi, p: Param, value: Any):
        label, hint = p.label, hint_text(p)
        if p.kind == "bool":
            h = gui.add_checkbox(label, bool(value), hint=hint)
        elif p.kind == "choice":
            h = gui.add_dropdown(label, p.choices, initial_value=str(value), hint=hint)
        elif p.kind == "int":
            h = gui.add_slider(label, int(p.low), int(p.high), 1, int(value), hint=hint)
        else:   # typed text, parsed on the server (a slider's number box mangles 6.2e-4)
            h = number_input.add_number_text(gui, label, value, hint)
            self.text_numbers.add(p.name)

        if self._guard is not None:
            why = self.unavailable.get(p.name)   # a disabled input's update (a hostile page) is refused
            self._guard.check(h, number_input.param_check(p) if why is None else (lambda value, why=why: why),
                              typed=p.name in self.text_numbers)

        @h.on_update
        def _(event, name=p.name, handle=h) -> None:
            self._requests.set_param(self.space.system, name, handle.value)

        return h

    def _track(self, gui: viser.GuiApi, p: Param, value: Any) -> Track:
        scale = "logarithmic" if p.logarithmic else "linear"
        t = Track(gui, p, value, self.handles[p.name], self._track_lock,
                  hint=f"Drag to explore {p.symbol or p.name} ({scale} scale, {p.range_text()}); the arrow "
                       "keys step it; type the exact value in the box above.")
        if self._guard is not None:
            why = self.unavailable.get(p.name)
            self._guard.check(t.slider, track_check(p) if why is None else (lambda value, why=why: why))
        return t

    def show(self, values: dict) -> None:
        """Bring every input to ``values`` (sim thread, after a preset or a reset)."""
        for name, h in self.handles.items():
            v = values[name]
            if name in self.text_numbers:
                h.value = number_input.shown(v)
                if name in self.tracks:
                    self.tracks[name].show(v)
            else:
                h.value = bool(v) if isinstance(v, bool) else (str(v) if isinstance(v, str) else v)

    def set_visible(self, visible: bool) -> None:
        for f in self.folders:
            f.visible = visible


def group_folder(controls: ParamControls, group: str) -> Any:
    """The folder of one parameter group (ParamControls makes one per group that has inputs)."""
    shown = [g for g, ps in controls.space.groups().items() if any(p.name not in SCENARIO_ONLY for p in ps)]
    return controls.folders[shown.index(group)]


@dataclass
class TourStep:
    """One step: its text, and what its *apply* button does — the ``settings`` (parameter,
    value) through the controls, then the simulator ``actions`` (the table's step/push).
    ``watch_s`` is how long to watch for the effect the text claims (tests/test_tour.py checks
    every step's claim after that long). ``reset``: press **reset** after the settings (the run
    starts again from them; the rotor's tour needs it where a switch would kick the rotor)."""

    title: str
    text: str
    settings: tuple[tuple[str, Any], ...] = ()
    actions: tuple[str, ...] = ()
    watch_s: float = 1.5
    reset: bool = False


def _value_text(v: Any) -> str:
    return ("on" if v else "off") if isinstance(v, bool) else f"{v:g}" if isinstance(v, float) else str(v)


class Tour:
    """A few teaching steps, at the top of the controls tab (the text stays beside the controls
    while the user acts). Each step's *apply* button sets exactly what the step lists, through
    the same handles as the user's own inputs (``apply(step)``, given by the view)."""

    def __init__(self, gui: viser.GuiApi, steps: list[TourStep], apply: Callable[[TourStep], None],
                 space: ParamSpace, order: float | None = None):
        self.steps, self.index, self._apply, self.space = steps, 0, apply, space
        with gui.add_folder("guided tour", expand_by_default=True, order=order) as self.nav:
            self.text = gui.add_markdown(self._md())
            self.apply_button = gui.add_button("apply this step", hint="Sets what the step lists, as if you "
                                                                      "moved those controls yourself.")
            back = gui.add_button("◀ back")
            nxt = gui.add_button("next ▶")
        back.on_click(lambda _: self.go(-1))
        nxt.on_click(lambda _: self.go(+1))
        self.apply_button.on_click(lambda _: self.apply_current())

    def does(self, s: TourStep) -> str:
        """What *apply* sets, in the controls' own labels."""
        parts = [f"{self.space[n].label} = {_value_text(v)}" for n, v in s.settings]
        parts += ["press **reset**"] if s.reset else []     # in apply_step's order: reset, then the actions
        parts += [f"press **{a}**" for a in s.actions]
        return "; ".join(parts)

    def _md(self) -> str:
        s = self.steps[self.index]
        does = self.does(s)
        return (f"**Tour {self.index + 1}/{len(self.steps)} — {s.title}**\n\n{s.text}"
                + (f"\n\n*apply:* {does}" if does else ""))

    def go(self, delta: int) -> None:
        # only the tour's own markdown changes: no simulation state is touched
        self.index = max(0, min(len(self.steps) - 1, self.index + delta))
        self.text.content = self._md()

    def apply_current(self) -> None:
        self._apply(self.steps[self.index])

    def set_visible(self, visible: bool) -> None:
        self.nav.visible = visible


def apply_step(controls: "ParamControls", requests: Requests, system: str, step: TourStep) -> None:
    """A tour step's *apply*: each setting through its input handle (assigning a handle's value
    runs the same callback as the user's own input), then the step's actions."""
    for name, value in step.settings:
        controls.handles[name].value = (number_input.shown(value) if name in controls.text_numbers else value)
    if step.reset:
        requests.command(Kind.RESET)
    for action in step.actions:
        requests.trigger(system, action)


def tour_in_controls(gui: viser.GuiApi, steps: list[TourStep], controls: "ParamControls", requests: Requests,
                     system: str, above: Any = None) -> Tour:
    """The tour at the top of the controls tab (call inside the controls tab's context), above
    the parameter folders (or above ``above``)."""
    first = min([f.order for f in controls.folders] + ([above.order] if above is not None else []), default=0.0)
    return Tour(gui, steps, lambda step: apply_step(controls, requests, system, step), controls.space,
                order=first - 1.0)


@dataclass
class RunControls:
    """Shared controls (both systems): system, preset, run/pause/reset, speed, view, export,
    and the standards report (``report``, issue 27)."""

    system: Any
    preset: Any
    paper_values: Any
    run: Any
    pause: Any
    reset: Any
    speed: Any
    exaggeration: Any
    window: Any
    export: Any
    _muted: list = None  # type: ignore[assignment]  # [True] while the server rewrites the preset list
    report: Any = None

    def show_presets(self, names: list[str], current: str | None) -> None:
        """Offer ``names`` (the active machine's presets) with ``current`` selected, without
        loading anything (a server-side change of a dropdown runs its callback too)."""
        self._muted[0] = True
        try:
            if tuple(names) != tuple(self.preset.options):
                self.preset.options = tuple(names)
            if current in names:
                self.preset.value = current
        finally:
            self._muted[0] = False

    @classmethod
    def build(cls, gui: viser.GuiApi, systems: list[str], system: str, presets: list[str], preset: str,
              requests: Requests, exaggeration: float) -> "RunControls":
        sys_dd = gui.add_dropdown("machine", tuple(systems), initial_value=system,
                                  hint="Which machine to simulate; the other one pauses and keeps its state.")
        preset_dd = gui.add_dropdown("preset", tuple(presets), initial_value=preset,
                                     hint="Load a preset's values (assets/presets/*.toml) and reset.")
        paper = gui.add_button("reset to paper values", hint="Reload the reference preset of this machine and reset.")
        with gui.add_folder("run", expand_by_default=True):
            buttons = gui.add_button_group("simulation", ("run", "pause", "reset"))
            gui.add_html(f'<div style="{HELP_STYLE}">{KEYS_HINT}</div>')
            speed = gui.add_dropdown("simulation speed", SPEEDS, initial_value="1×",
                                     hint="Simulated seconds per wall-clock second (1× = true real time).")
        with gui.add_folder("view", expand_by_default=False):
            exag = gui.add_slider("displacement exaggeration [×]", 1.0, 400.0, 1.0, round(exaggeration),
                                  hint="Drawn displacement = real displacement × this factor; real values "
                                       "stay in µm in the plots and figures.")
            window = gui.add_dropdown("plot window", WINDOWS, initial_value=window_label(0.2),
                                      hint="Simulated time shown in the time plots: 0.05 s = ten revolutions "
                                           "at 200 Hz; 0.2 s holds the 0.1 s switch-on of Fig. 7; 1 s a table step.")
            export = gui.add_button("download recorded traces (CSV)",
                                    hint="The last seconds of every channel, at the full sample rate.")
            report = gui.add_button("standards report (HTML)",
                                    hint="ISO 14839-3 zone and margins per axis, stable ranges, API 617 separation "
                                         "margins and unbalance response, the paper's claims vs simulated — "
                                         "`maglev report` for the values shown (docs/report.md); a few seconds.")
        hotkeys(gui, requests)
        sys_dd.on_update(lambda e: requests.command(Kind.SYSTEM, sys_dd.value))
        muted = [False]
        preset_dd.on_update(lambda e: None if muted[0] else requests.command(Kind.PRESET, preset_dd.value))
        paper.on_click(lambda e: requests.command(Kind.PAPER_VALUES))
        buttons.on_click(lambda e: requests.command(Kind(buttons.value)))
        speed.on_update(lambda e: requests.command(Kind.SPEED, speed_factor(speed.value)))
        exag.on_update(lambda e: requests.command(Kind.EXAGGERATION, exag.value))
        window.on_update(lambda e: requests.command(Kind.WINDOW, window_seconds(window.value)))
        export.on_click(lambda e: requests.command(Kind.EXPORT, e.client))
        report.on_click(lambda e: requests.command(Kind.REPORT, e.client))
        return cls(sys_dd, preset_dd, paper, buttons, buttons, buttons, speed, exag, window, export, muted, report)


#: the viewer hotkeys (mjviser's convention) and the request each one queues
HOTKEYS = (("space", "run / pause", Kind.RUN_PAUSE), ("backspace", "reset", Kind.RESET))
KEYS_HINT = "Keys: <b>Space</b> run / pause · <b>Backspace</b> reset (outside a text box)"


def hotkeys(gui: viser.GuiApi, requests: Requests) -> list[Any]:
    """Space and Backspace as viser commands with hotkeys (its command palette binds them in the
    page; a key typed into a text box stays in the box)."""
    out = []
    for key, label, kind in HOTKEYS:
        c = gui.add_command(label, description=f"hotkey {key.capitalize()}", hotkey=key)
        c.on_trigger(lambda e, kind=kind: requests.command(kind))
        out.append(c)
    return out


def action_buttons(gui: viser.GuiApi, system: str, actions: tuple[str, ...], requests: Requests,
                   labels: dict[str, str] | None = None) -> list[Any]:
    """One button per simulator action (the table's ``step`` and ``push``)."""
    out = []
    for a in actions:
        b = gui.add_button((labels or {}).get(a, a))
        b.on_click(lambda e, a=a: requests.trigger(system, a))
        out.append(b)
    return out

