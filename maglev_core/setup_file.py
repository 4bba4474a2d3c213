"""A setup as a file: the current values as a preset TOML, and the same setup in a CSV header.

* :func:`preset_toml` writes ``base = "<preset>"`` and only the values that differ from that
  preset, so ``maglev simulate FILE.toml`` (and the dashboard's upload) rebuild exactly these
  values from a shipped preset.
* :func:`csv_header` starts every exported CSV (dashboard and ``maglev simulate --csv``) with
  comment lines: the project version, the preset, and *every* value, as TOML behind ``# ``
  between two marker lines. :func:`setup_from_csv` reads them back; ``load_preset`` accepts
  such a ``.csv`` path, so ``maglev simulate run.csv`` reruns a downloaded run.

Hand-written because TOML writing is not in the standard library (``tomllib`` only reads)
and these files are flat: strings, booleans and numbers.
"""

from __future__ import annotations

import json
import math
from typing import Any, Mapping

from . import __version__

BEGIN = "# --- setup (TOML; `maglev simulate THIS.csv` reruns it) ---"
END = "# --- end of setup ---"


class SetupError(ValueError):
    """A file is not a setup (one line, for users)."""


def toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)   # a TOML basic string for these plain strings
    if isinstance(v, int):
        return str(v)
    x = float(v)
    if not math.isfinite(x):
        raise SetupError(f"cannot write the non-finite value {v!r}")
    return repr(x)


def changed_values(values: Mapping[str, Any], base_values: Mapping[str, Any]) -> dict[str, Any]:
    """The values that differ from the base preset's (in declaration order)."""
    return {k: v for k, v in values.items() if k not in base_values or base_values[k] != v}


def _values(n: int) -> str:
    """'1 value', '2 values' (and '0 values')."""
    return f"{n} value" if n == 1 else f"{n} values"


def preset_toml(base: str, values: Mapping[str, Any], base_values: Mapping[str, Any],
                description: str = "") -> str:
    """A preset file: ``base`` plus the values that differ from it."""
    changed = changed_values(values, base_values)
    lines = [f"# Maglev Lab {__version__}: a setup saved from the dashboard "
             f"({_values(len(changed))} changed from {base})",
             f"base = {toml_value(base)}",
             f"description = {toml_value(description or f'{base} with {_values(len(changed))} changed')}",
             "", "[params]"]
    lines += [f"{k} = {toml_value(v)}" for k, v in changed.items()]
    return "\n".join(lines) + "\n"


def csv_header(system: str, preset: str, values: Mapping[str, Any], note: str = "") -> str:
    """Comment lines for the top of a CSV: version, preset and every value (ends with ``\\n``)."""
    lines = [f"# Maglev Lab {__version__} · {system} · preset {preset}" + (f" · {note}" if note else ""),
             BEGIN,
             f"# system = {toml_value(system)}",
             f"# description = {toml_value(f'setup of a recorded run (preset {preset})')}",
             "# [params]"]
    lines += [f"# {k} = {toml_value(v)}" for k, v in values.items()]
    lines.append(END)
    return "\n".join(lines) + "\n"


def setup_from_csv(text: str) -> str:
    """The TOML of the setup in a CSV header written by :func:`csv_header`."""
    out, inside = [], False
    for line in text.splitlines():
        if not line.startswith("#"):
            break
        if line.strip() == BEGIN:
            inside = True
        elif line.strip() == END:
            if inside:
                return "\n".join(out) + "\n"
        elif inside:
            out.append(line[2:] if line.startswith("# ") else line[1:])
    raise SetupError("no setup header (a CSV from the dashboard or `maglev simulate --csv` starts with one)")
