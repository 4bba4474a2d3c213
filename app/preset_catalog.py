"""The presets a page may load, and which preset each machine's values started from.

Built once (main thread) from the shipped presets and a file named on the server's command
line; afterwards only the sim thread resolves a name (:meth:`PresetCatalog.resolve`) and
records where the values came from (:attr:`PresetCatalog.current`), which the page reads for
the preset dropdown, a downloaded setup and the CSV header. A name a client sends that is not
in :attr:`sources` loads nothing.
"""

from __future__ import annotations

from typing import Any, Iterable

from maglev_core.presets import load_preset, preset_names

#: the paper's values of each machine ("reset to paper values")
REFERENCE = {"bearing": "xu2017", "table": "hu2009", "rotor": "xu2017-rotor"}


def system_of(name: str) -> str | None:
    try:
        return load_preset(name).system
    except Exception:  # noqa: BLE001 - a broken preset is simply not offered
        return None


class PresetCatalog:
    def __init__(self, systems: Iterable[str], first: Any, command_line: str | None = None):
        """``first`` is the loaded start preset; ``command_line`` the name or file given with
        ``--preset`` (a file becomes loadable under its path)."""
        systems = list(systems)
        machine = {n: system_of(n) for n in preset_names()}   # each preset file read once
        #: label -> what load_preset reads: the shipped presets of the machines shown here, and a
        #: file named on the command line
        self.sources = {n: n for n, m in machine.items() if m in systems}
        first_label = first.name
        if command_line is not None and str(command_line).endswith(".toml"):
            first_label = str(command_line)
            self.sources[first_label] = str(command_line)
            machine[first_label] = first.system
        self.labels = list(self.sources)
        #: the preset dropdown shows the active machine's presets only
        self.of_system = {s: [n for n in self.labels if machine[n] == s] for s in systems}
        #: machine -> the preset its current values started from (sim thread writes it)
        self.current = {s: REFERENCE[s] for s in systems}
        self.current[first.system] = first_label

    def resolve(self, label: str) -> tuple[str, dict] | None:
        """(machine, values) of a preset offered in the dropdown, recorded as that machine's
        current preset; None for anything else."""
        source = self.sources.get(label)
        if source is None:
            return None
        p = load_preset(source)
        self.current[p.system] = label
        return p.system, dict(p.values)

    def reference(self, system: str) -> dict:
        """The machine's paper values, recorded as its current preset."""
        self.current[system] = REFERENCE[system]
        return dict(load_preset(REFERENCE[system]).values)

    def loaded_setup(self, system: str, base: str | None) -> None:
        """An uploaded setup was loaded: later downloads are relative to the shipped preset it
        was based on (else the machine's reference)."""
        self.current[system] = base if base in self.labels else REFERENCE[system]


__all__ = ["PresetCatalog", "REFERENCE", "system_of"]
