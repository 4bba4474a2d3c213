"""Writing what a sweep found: points.csv, result.nc (xarray, netCDF via scipy), summary.json.

Every output is written to a temporary file beside it and renamed into place, so a file is
either the previous one or the new one, never half-written. Finished points are also
appended to ``points.jsonl`` as they arrive (JSON keeps every float exactly); that journal is
what ``--resume`` reads, and what is left if the process is killed outright.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import sys
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import numpy as np

from .. import atomic
from ..params import ParamError

JOURNAL = "points.jsonl"
SPEC = "spec.json"
SUMMARY = "summary.json"
CSV_NAME = "points.csv"
NC_NAME = "result.nc"


def atomic_write(path: Path, data: bytes | str) -> None:
    """``data`` to ``path``, complete or not at all (:func:`maglev_core.atomic.atomic_write`)."""
    raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    with atomic.atomic_write(path, "wb") as fh:
        fh.write(raw)


def json_text(obj: Any) -> str:
    from ..cli import json_ready  # late: the CLI imports this package

    return json.dumps(json_ready(obj), indent=1, allow_nan=False) + "\n"


def prepare_dir(out: Path, resume: bool) -> None:
    """Check (do not create) the output folder: a fresh sweep needs a new or empty folder; a
    resumed one a readable spec and a journal that is a regular file (or none yet)."""
    if out.exists() and not out.is_dir():
        raise ParamError(f"--out {out}: exists and is not a folder")
    if not resume and out.is_dir() and any(out.iterdir()):
        raise ParamError(f"--out {out}: folder is not empty (continue it with --resume, or choose another)")
    if resume:
        if not (out / SPEC).exists():
            raise ParamError(f"--resume: {out} holds no sweep to continue (no {SPEC})")
        read_spec(out)
        atomic.output_target(out / JOURNAL)      # appended to: a regular file or none, never a folder or FIFO
    parent = out.parent if not out.exists() else out
    if not parent.exists():
        raise ParamError(f"--out {out}: folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise ParamError(f"--out {out}: {parent} is not writable")


def read_spec(out: Path) -> dict:
    """The study an output folder holds (``spec.json``), or one line saying why it cannot be read."""
    path = out / SPEC
    try:
        atomic.output_target(path)               # a regular file (not a folder, FIFO or device)
        if path.stat().st_size > MAX_SPEC_BYTES:
            raise ParamError(f"--resume: {path} is larger than {MAX_SPEC_BYTES // 1024} KiB; not a study's spec")
        spec = json.loads(path.read_text(encoding="utf-8"))
    except atomic.OutputError:
        raise ParamError(f"--resume: {path} is not a study's spec (not a regular file)") from None
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
        raise ParamError(f"--resume: {path} is not a study's spec (not JSON text)") from None
    except OSError as exc:
        raise ParamError(f"--resume: cannot read {path}: {exc.strerror or exc}") from None
    if not isinstance(spec, dict) or "kind" not in spec:
        raise ParamError(f"--resume: {path} is not a study's spec (no \"kind\")")
    return spec


#: a spec holds the base values and the grid: far below this
MAX_SPEC_BYTES = 16 << 20


def start_dir(out: Path, spec: Mapping[str, Any], resume: bool) -> dict[int, dict]:
    """Create the folder and the spec (fresh), or check the spec and read the journal (resume)."""
    if resume:
        old = read_spec(out)
        new = json.loads(json_text(spec))
        if old != new:
            diff = sorted(str(k) for k in set(old) | set(new) if old.get(k) != new.get(k))
            raise ParamError(f"--resume: {out} holds a different study (differs in {', '.join(diff)})")
        done, skipped = read_journal(out / JOURNAL)
        if skipped:
            print(f"maglev: note: --resume: {skipped} line(s) of {out / JOURNAL} are not finished points; "
                  "those points run again", file=sys.stderr)
        return done
    try:
        out.mkdir(exist_ok=True)
        atomic_write(out / SPEC, json_text(spec))
    except atomic.OutputError:
        raise                           # one line already
    except OSError as exc:
        raise ParamError(f"--out {out}: {exc.strerror or exc}") from None
    return {}


def read_journal(path: Path) -> tuple[dict[int, dict], int]:
    """The finished points of a journal (index -> flat report) and how many lines were not one.

    A line that is not ``{"i": <index ≥ 0>, "r": {…}}`` — cut by a kill, or damaged — is skipped:
    that point runs again. Read as bytes, so a binary line is skipped too."""
    done: dict[int, dict] = {}
    skipped = 0
    if not path.exists():
        return done, skipped
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ParamError(f"--resume: cannot read {path}: {exc.strerror or exc}") from None
    for line in raw.splitlines():
        if not line.strip():
            continue
        try:
            rec = json.loads(line.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
            rec = None
        i = rec.get("i") if isinstance(rec, dict) else None
        r = rec.get("r") if isinstance(rec, dict) else None
        if type(i) is not int or i < 0 or not isinstance(r, dict):
            skipped += 1
            continue
        done[i] = r
    return done, skipped


class Journal:
    def __init__(self, path: Path):
        self._fh = path.open("a", encoding="utf-8")

    def add(self, indices: Iterable[int], rows: Iterable[dict]) -> None:
        self._fh.write("".join(json.dumps({"i": i, "r": r}) + "\n" for i, r in zip(indices, rows)))
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "" if math.isnan(value) else repr(value)
    return str(value)


def columns_of(rows: Sequence[dict | None], first: Sequence[str]) -> list[str]:
    """Result columns: ``first`` then every other path in order of appearance."""
    cols = list(first)
    seen = set(cols)
    for r in rows:
        if r:
            for k in r:
                if k not in seen:
                    seen.add(k)
                    cols.append(k)
    return cols


def csv_text(settings: Sequence[Mapping[str, Any]], param_cols: Sequence[str], rows: Sequence[dict | None],
             result_cols: Sequence[str], index_cols: Mapping[str, Sequence[Any]] | None = None) -> str:
    """One row per point: index, [extra index columns], parameters, done, results (floats exact)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    extra = list(index_cols or {})
    w.writerow(["index", *extra, *param_cols, "done", *result_cols])
    for i, (s, r) in enumerate(zip(settings, rows)):
        w.writerow([i, *[_cell(index_cols[c][i]) for c in extra], *[_cell(s.get(p)) for p in param_cols],
                    _cell(r is not None), *[_cell(r.get(c) if r else None) for c in result_cols]])
    return buf.getvalue()


def numeric_column(rows: Sequence[dict | None], path: str) -> np.ndarray | None:
    """Float array of one result path (bools as 0/1, missing as NaN); None if it is not numeric."""
    out = np.full(len(rows), np.nan)
    for i, r in enumerate(rows):
        if r is None or r.get(path) is None:
            continue
        v = r[path]
        if isinstance(v, str):
            return None
        out[i] = float(v)
    return out


def write_netcdf(path: Path, dims: Sequence[str], shape: Sequence[int], coords: Mapping[str, Any],
                 rows: Sequence[dict | None], result_cols: Sequence[str], extra_vars: Mapping[str, Any],
                 attrs: Mapping[str, Any]) -> None:
    """The labelled N-D result (xarray Dataset) as netCDF 3, written by scipy."""
    import xarray as xr

    data = {}
    for c in result_cols:
        col = numeric_column(rows, c)
        if col is not None:
            data[c] = (tuple(dims), col.reshape(shape))
    data["done"] = (tuple(dims), np.array([r is not None for r in rows], dtype=np.int8).reshape(shape))
    data.update(extra_vars)
    ds = xr.Dataset(data, coords=dict(coords), attrs={k: _attr(v) for k, v in attrs.items()})
    atomic_write(path, ds.to_netcdf(engine="scipy"))   # netCDF 3 bytes in memory, then one atomic write


def _attr(v: Any) -> Any:
    if isinstance(v, bool):
        return int(v)
    if isinstance(v, (int, float, str)):
        return v
    return json_text(v)
