"""Presets: human-editable TOML files under ``assets/presets/`` holding parameter values.

A preset names its system and either gives a value to every parameter of that system
(a *reference* preset, e.g. ``xu2017`` with the paper's Table 1) or names a ``base``
preset and overrides some values. Files are validated on load against the system's
:class:`~maglev_core.params.ParamSpace`; every problem is reported as one line.

File format::

    system = "bearing"                # which model (see maglev_core.systems)
    description = "one line for `maglev presets`"
    base = "xu2017"                   # optional: start from another preset
    [params]
    speed_hz = 200.0
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from .params import ParamError

#: Preset directory: ``assets/presets`` (a package, so it is found installed or from a checkout).
PRESET_DIR = Path(str(resources.files("assets"))) / "presets"


class PresetError(ParamError):
    """A preset is missing or broken. The message is one line, for users."""


@dataclass(frozen=True)
class Preset:
    name: str
    system: str
    description: str
    values: dict[str, Any]
    path: Path


def preset_names(directory: Path | None = None) -> list[str]:
    return sorted(p.stem for p in (directory or PRESET_DIR).glob("*.toml"))


def load_preset(name_or_path: str | Path, directory: Path | None = None) -> Preset:
    """Load and validate a preset by name (``xu2017``) or by path to a ``.toml`` file."""
    return _load(name_or_path, directory or PRESET_DIR, seen=())


#: limits on what a preset may be (each was a traceback before): name length, file size,
#: the depth of a base chain, and nesting inside the TOML (tomllib recurses)
MAX_NAME_CHARS = 240
MAX_FILE_BYTES = 1 << 20
MAX_BASE_DEPTH = 16


def _shown(text: str) -> str:
    return repr(text if len(text) <= 60 else text[:57] + "...")


def _load(name_or_path: str | Path, directory: Path, seen: tuple[str, ...]) -> Preset:
    from .systems import get_system  # late: systems import the models

    text = str(name_or_path)
    if len(text) > MAX_NAME_CHARS or "\0" in text:
        raise PresetError(f"preset name or path {_shown(text)} is too long ({len(text)} characters, "
                          f"at most {MAX_NAME_CHARS})" if len(text) > MAX_NAME_CHARS else "preset name contains a NUL character")
    if text.endswith(".csv"):   # a recorded run: its header holds the setup (setup_file.py)
        return _load_csv(Path(text), seen)
    path = Path(text) if text.endswith(".toml") else directory / f"{text}.toml"
    name = path.stem
    if name in seen:
        raise PresetError(f"preset {name}: base chain loops ({' -> '.join(seen + (name,))})")
    if len(seen) >= MAX_BASE_DEPTH:
        raise PresetError(f"preset {seen[0]}: base chain deeper than {MAX_BASE_DEPTH} presets")
    try:
        if path.is_dir():
            raise PresetError(f"preset {_shown(text)} is a folder, not a .toml file")
        if not path.is_file():
            known = ", ".join(preset_names(directory)) or "none"
            raise PresetError(f"unknown preset {_shown(text)} (known: {known})")
        if path.stat().st_size > MAX_FILE_BYTES:
            raise PresetError(f"preset {path.name}: larger than {MAX_FILE_BYTES // 1024} KiB; not a preset")
        raw = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise PresetError(f"preset {_shown(text)}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise PresetError(f"preset {path.name}: not UTF-8 text") from None
    try:
        data = tomllib.loads(raw)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise PresetError(f"preset {path.name}: not valid TOML ({str(exc).splitlines()[0]})") from None
    except RecursionError:
        raise PresetError(f"preset {path.name}: nested too deeply to be a preset") from None
    unknown_keys = set(data) - {"system", "description", "base", "params"}
    if unknown_keys:
        raise PresetError(f"preset {path.name}: unknown top-level key(s) {', '.join(sorted(unknown_keys))}")
    params = data.get("params", {})
    if not isinstance(params, dict):
        raise PresetError(f"preset {path.name}: [params] must be a table of NAME = VALUE")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise PresetError(f"preset {path.name}: description must be text in quotes")
    description = description.strip()
    for key in ("system", "base"):
        if key in data and not isinstance(data[key], str):
            raise PresetError(f"preset {path.name}: {key} must be a name in quotes")

    if "base" in data:
        base_name = str(data["base"])
        # a base is looked up beside the file first, then among the shipped presets
        base_dir = path.parent if (path.parent / f"{base_name}.toml").is_file() else PRESET_DIR
        base = _load(base_name, base_dir, seen + (name,))
        system_name = str(data.get("system", base.system))
        if system_name != base.system and base.system not in _base_systems(system_name):
            raise PresetError(f"preset {path.name}: system {system_name!r} differs from its base's {base.system!r}")
        values = dict(base.values)
        if system_name != base.system:  # e.g. a rotor on a bearing base: keep what the rotor declares
            space = get_system(system_name).space
            values = {k: val for k, val in values.items() if k in space}
    else:
        if "system" not in data:
            raise PresetError(f"preset {path.name}: needs 'system = ...' or 'base = ...'")
        system_name = str(data["system"])
        values = {}
    try:
        system = get_system(system_name)
    except KeyError as exc:
        raise PresetError(f"preset {path.name}: {exc.args[0]}") from None
    try:
        values.update(system.space.coerce_all(params))
        system.space.check_complete(values, f"preset {path.name}")
    except ParamError as exc:
        msg = str(exc)
        raise PresetError(msg if msg.startswith("preset ") else f"preset {path.name}: {msg}") from None
    return Preset(name=name, system=system_name, description=description, values=values, path=path)


def _base_systems(system_name: str) -> tuple[str, ...]:
    """Other systems whose presets may serve as this system's base (its SPACE contains theirs)."""
    from .systems import get_system

    try:
        return tuple(getattr(get_system(system_name).module, "BASE_SYSTEMS", ()))
    except KeyError:
        return ()


def _load_csv(path: Path, seen: tuple[str, ...]) -> Preset:
    """The setup in the comment header of a CSV written by the dashboard or ``maglev simulate``."""
    import tempfile  # noqa: PLC0415 - only here

    from .setup_file import SetupError, setup_from_csv  # noqa: PLC0415

    try:
        with path.open(encoding="utf-8") as fh:
            head = "".join(line for _, line in zip(range(1000), fh))
    except OSError as exc:
        raise PresetError(f"cannot read {path}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise PresetError(f"{path.name}: not a text file") from None
    try:
        toml = setup_from_csv(head)
    except SetupError as exc:
        raise PresetError(f"{path.name}: {exc}") from None
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp) / f"{path.stem}.toml"
        tmp_path.write_text(toml, encoding="utf-8")
        p = _load(tmp_path, PRESET_DIR, seen)
    return Preset(name=p.name, system=p.system, description=p.description, values=p.values, path=path)
