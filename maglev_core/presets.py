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

import os
import re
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
    text = str(name_or_path)
    if len(text) > MAX_NAME_CHARS or "\0" in text:
        raise PresetError(f"preset name or path {_shown(text)} is too long ({len(text)} characters, "
                          f"at most {MAX_NAME_CHARS})" if len(text) > MAX_NAME_CHARS else "preset name contains a NUL character")
    if text.endswith(".csv"):   # a recorded run: its header holds the setup (setup_file.py)
        return _load_csv(Path(text))
    if text.endswith(".toml"):
        return _load(Path(text), seen=())
    directory = directory or PRESET_DIR
    if not BASE_NAME.fullmatch(text) or not (directory / f"{text}.toml").is_file():
        raise PresetError(f"unknown preset {_shown(text)} (known: {', '.join(preset_names(directory)) or 'none'})")
    return _load(directory / f"{text}.toml", seen=())


#: limits on what a preset may be (each was a traceback before): name length, file size,
#: the depth of a base chain, and nesting inside the TOML (tomllib recurses)
MAX_NAME_CHARS = 240
MAX_FILE_BYTES = 1 << 20
MAX_BASE_DEPTH = 16
#: a preset *name* (``xu2017``, and every ``base``): no folder, no leading dot, at most 100 characters
BASE_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]{0,99}", re.ASCII)


def _shown(text: str) -> str:
    return repr(text if len(text) <= 60 else text[:57] + "...")


def base_path(base: str, preset_path: Path) -> Path:
    """The file a preset's ``base = "NAME"`` means: ``NAME.toml`` in the same folder as the
    preset (never the preset itself: a user's ``xu2017.toml`` with ``base = "xu2017"`` starts
    from the shipped one), else the shipped preset ``NAME``. A path (absolute, ``../``, any
    folder) is refused by its form alone, so the message never tells whether a file exists
    anywhere but beside the preset."""
    name = base[:-len(".toml")] if base.endswith(".toml") else base
    if not BASE_NAME.fullmatch(name):
        raise PresetError(f"preset {preset_path.name}: base must name a shipped preset or a .toml file in the "
                          f"same folder (no folder in it), got {_shown(base)}")
    beside = preset_path.parent / f"{name}.toml"
    try:
        if beside.is_file() and not os.path.samefile(beside, preset_path):
            return beside
    except OSError:
        pass
    shipped = PRESET_DIR / f"{name}.toml"
    if shipped.is_file():
        return shipped
    raise PresetError(f"preset {preset_path.name}: unknown base {_shown(base)} (shipped: "
                      f"{', '.join(preset_names())}; or a .toml file beside it)")


def _read(path: Path) -> str:
    """The text of a preset file (a BOM at its start is dropped), or one-line PresetError."""
    shown = _shown(str(path))
    try:
        if path.is_dir():
            raise PresetError(f"preset {shown} is a folder, not a .toml file")
        if not path.is_file():
            raise PresetError(f"unknown preset {shown} (no such file)")
        if path.stat().st_size > MAX_FILE_BYTES:
            raise PresetError(f"preset {_shown(path.name)}: larger than {MAX_FILE_BYTES // 1024} KiB; not a preset")
        return path.read_text(encoding="utf-8-sig")   # utf-8-sig: Windows editors start files with a BOM
    except OSError as exc:
        raise PresetError(f"preset {shown}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise PresetError(f"preset {_shown(path.name)}: not UTF-8 text") from None


def _load(path: Path, seen: tuple[tuple[str, str], ...]) -> Preset:
    """``seen``: (real path, name) of the presets whose base chain led here (loop check)."""
    from .systems import get_system  # late: systems import the models

    name = path.stem
    key = os.path.realpath(path)
    if any(k == key for k, _ in seen):
        raise PresetError(f"preset {seen[0][1]}: base chain loops ({' -> '.join([n for _, n in seen] + [name])})")
    if len(seen) >= MAX_BASE_DEPTH:
        raise PresetError(f"preset {seen[0][1]}: base chain deeper than {MAX_BASE_DEPTH} presets")
    raw = _read(path)
    label = _shown(path.name) if len(path.name) > 60 else path.name
    try:
        data = tomllib.loads(raw)
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise PresetError(f"preset {label}: not valid TOML ({str(exc).splitlines()[0]})") from None
    except RecursionError:
        raise PresetError(f"preset {label}: nested too deeply to be a preset") from None
    unknown_keys = set(data) - {"system", "description", "base", "params"}
    if unknown_keys:
        raise PresetError(f"preset {label}: unknown top-level key(s) {_shown(', '.join(sorted(unknown_keys)))}")
    params = data.get("params", {})
    if not isinstance(params, dict):
        raise PresetError(f"preset {label}: [params] must be a table of NAME = VALUE")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise PresetError(f"preset {label}: description must be text in quotes")
    description = description.strip()
    for k in ("system", "base"):
        if k in data and not isinstance(data[k], str):
            raise PresetError(f"preset {label}: {k} must be a name in quotes")

    if "base" in data:
        base = _load(base_path(data["base"], path), seen + ((key, name),))
        system_name = str(data.get("system", base.system))
        if system_name != base.system and base.system not in _base_systems(system_name):
            raise PresetError(f"preset {label}: system {_shown(system_name)} differs from its base's {base.system!r}")
        values = dict(base.values)
        if system_name != base.system:  # e.g. a rotor on a bearing base: keep what the rotor declares
            space = get_system(system_name).space
            values = {k: val for k, val in values.items() if k in space}
    else:
        if "system" not in data:
            raise PresetError(f"preset {label}: needs 'system = ...' or 'base = ...'")
        system_name = str(data["system"])
        values = {}
    try:
        system = get_system(system_name)
    except KeyError as exc:
        raise PresetError(f"preset {label}: {exc.args[0]}") from None
    try:
        values.update(system.space.coerce_all(params))
        system.space.check_complete(values, f"preset {label}")
    except ParamError as exc:
        msg = str(exc)
        raise PresetError(msg if msg.startswith("preset ") else f"preset {label}: {msg}") from None
    return Preset(name=name, system=system_name, description=description, values=values, path=path)


def _base_systems(system_name: str) -> tuple[str, ...]:
    """Other systems whose presets may serve as this system's base (its SPACE contains theirs)."""
    from .systems import get_system

    try:
        return tuple(getattr(get_system(system_name).module, "BASE_SYSTEMS", ()))
    except KeyError:
        return ()


def _load_csv(path: Path) -> Preset:
    """The setup in the comment header of a CSV written by the dashboard or ``maglev simulate``."""
    import tempfile  # noqa: PLC0415 - only here

    from .setup_file import SetupError, setup_from_csv  # noqa: PLC0415

    try:
        with path.open(encoding="utf-8-sig") as fh:
            head = "".join(line for _, line in zip(range(1000), fh))
    except OSError as exc:
        raise PresetError(f"cannot read {_shown(str(path))}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise PresetError(f"{_shown(path.name)}: not a text file") from None
    try:
        toml = setup_from_csv(head)
    except SetupError as exc:
        raise PresetError(f"{_shown(path.name)}: {exc}") from None
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp) / f"{path.stem}.toml"
        tmp_path.write_text(toml, encoding="utf-8")
        p = _load(tmp_path, seen=())
    return Preset(name=p.name, system=p.system, description=p.description, values=p.values, path=path)
