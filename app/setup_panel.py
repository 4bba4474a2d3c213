"""Save and load a setup in the page (maglev_core/setup_file.py does the file formats).

* **download setup (TOML)**: the active machine's values as a preset file, ``base =`` the
  preset they started from and only the changed values; ``maglev simulate FILE`` runs it.
* **load setup**: a preset TOML (or a CSV this project wrote): validated exactly as
  ``maglev simulate`` would (``load_preset``); a bad file gives a one-line message here and
  changes nothing; a good one is queued for the sim thread like a preset. The file's name,
  description and the message about it are shown as text (:func:`app.text.literal`), never
  as HTML or markdown; the file reaches this control only through app/message_gate.py.
"""

from __future__ import annotations

import tempfile
import tomllib
from pathlib import Path
from typing import Any

import viser

from maglev_core.presets import PRESET_DIR, PresetError, load_preset

from .labels import chip
from .message_gate import name_problem
from .request_queue import Kind
from .text import literal

MAX_BYTES = 1_000_000


class SetupControls:
    def __init__(self, gui: viser.GuiApi, requests: Any, systems: tuple[str, ...], gate: Any = None):
        self._requests, self._systems = requests, systems
        #: the machine and values of the last loaded setup: its chip shows while they are in use
        self.loaded: tuple[str, dict] | None = None
        with gui.add_folder("save / load setup", expand_by_default=False) as self.folder:
            self.download = gui.add_button("download setup (TOML)",
                                           hint="The current values as a preset file: base = the preset, "
                                                "only the changed values. `maglev simulate FILE` runs it.")
            self.upload = gui.add_upload_button("load setup (TOML or CSV)", mime_type=".toml,.csv,text/plain",
                                                hint="A preset file, or a CSV downloaded here: checked first; "
                                                     "a bad file changes nothing.")
            self.message = gui.add_markdown("", visible=False)
        self.download.on_click(lambda e: requests.command(Kind.DOWNLOAD_SETUP, e.client))
        self.upload.on_upload(lambda e: self.received(self.upload.value.name, self.upload.value.content))
        if gate is not None:   # file transfers go only to this control, at most MAX_BYTES (app/message_gate.py)
            gate.accept_uploads(self.upload, MAX_BYTES)

    def received(self, name: str, content: bytes) -> None:
        """Validate an uploaded file (any thread: no simulator is touched) and queue it."""
        try:
            preset = parse_upload(name, content)
        except PresetError as exc:
            self.loaded = None
            self.say(f"{chip('red', 'NOT LOADED')} {literal(str(exc))} — nothing was changed.")
            return
        if preset.system not in self._systems:
            self.loaded = None
            self.say(f"{chip('red', 'NOT LOADED')} machine {literal(repr(preset.system))} is not available here — nothing was changed.")
            return
        self._requests.setup(preset.system, preset.values, base_of(content))
        self.loaded = (preset.system, dict(preset.values))
        about = f": {literal(preset.description)}" if preset.description else ""   # a hand-written file may have none
        self.say(f"{chip('green', 'LOADED')} **{literal(preset.name)}** ({preset.system}){about}")

    def say(self, text: str) -> None:
        """Show ``text`` (markdown: anything from the file in it went through :func:`app.text.literal`)."""
        self.message.content = text
        self.message.visible = True

    def follow(self, active: str, values: dict) -> None:
        """Sim thread, after the values or the machine changed: the "LOADED …" chip shows only
        while the active machine runs the loaded values (it stayed after "reset to paper values"
        and on other machines); once the values differ it is gone for good, and a "NOT LOADED"
        line goes with the next change."""
        loaded = self.loaded
        same = (loaded is not None and loaded[0] == active
                and all(values.get(k) == v for k, v in loaded[1].items()))
        if loaded is not None and loaded[0] == active and not same:
            self.loaded = None
        if self.message.visible != same:
            self.message.visible = same


def base_of(content: bytes) -> str | None:
    """The ``base`` a (valid) preset file names, if any."""
    try:
        base = tomllib.loads(content.decode("utf-8-sig")).get("base")   # a BOM as the presets accept it
    except (tomllib.TOMLDecodeError, UnicodeDecodeError):
        return None
    return str(base) if base is not None else None


def parse_upload(name: str, content: bytes):
    """A :class:`~maglev_core.presets.Preset` from an uploaded file, or :class:`PresetError`."""
    why = name_problem(name)
    if why is not None:
        raise PresetError(f"the file is not loaded: {why}")
    if len(content) > MAX_BYTES:
        raise PresetError(f"{name}: larger than {MAX_BYTES // 1000} kB, not a setup")
    suffix = ".csv" if name.lower().endswith(".csv") else ".toml"
    stem = Path(name).stem.replace("/", "_") or "upload"
    if (PRESET_DIR / f"{stem}.toml").is_file():   # never shadow a shipped preset's name as a base
        stem = f"{stem}-uploaded"
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{stem}{suffix}"
        path.write_bytes(content)
        return load_preset(path)
