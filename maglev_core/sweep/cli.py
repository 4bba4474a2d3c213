"""``maglev sweep``, ``maglev montecarlo`` and ``maglev analyze --map``: arguments and handlers.

``register(sub)`` adds the two subcommands to the main parser; ``add_map_arguments`` adds
``--map`` to ``analyze``. Everything is validated (names, ranges, N, distributions, output
folder, scheduler) before the first file is written: a bad input is one line, exit 2.
"""

from __future__ import annotations

import argparse
import difflib
import math
import re
import sys
import time
from datetime import datetime
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from .. import budget
from ..atomic import check_folder
from ..numbers import number_arg, whole_arg
from ..params import ParamError
from . import engine, results, spec


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("preset", help="preset name (see `maglev presets`) or path to a .toml file")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="override a parameter")
    p.add_argument("--metric", action="append", default=[], metavar="PATH",
                   help="report path to keep, e.g. metrics.after.pp_current_A (default: all; stable and "
                        "touchdown always)")
    p.add_argument("--duration", type=number_arg, default=None, metavar="S", help="simulated time per run, s")
    p.add_argument("--out", type=Path, default=None, metavar="DIR", help="output folder (new or empty)")
    p.add_argument("--resume", action="store_true", help="continue the interrupted study in --out DIR")
    p.add_argument("--workers", type=whole_arg(1), default=None, metavar="N",
                   help="local worker processes (default: the number of cores)")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                   help="run the batches on this existing Dask distributed cluster")
    budget.add_argument(p)


def register(sub) -> dict:
    s = sub.add_parser("sweep", help="grid of 1-3 parameters, every report metric per point")
    _common(s)
    s.add_argument("--grid", action="append", default=[], metavar="NAME=START:STOP:N",
                   help="a grid axis (N values from START to STOP, or NAME=V1,V2,...); 1-3 axes")
    s.add_argument("--color", default=None, metavar="PATH", help="metric coloured in the 2-D heatmap")
    m = sub.add_parser("montecarlo", help="random draws, statistics, paired comparison of variants")
    _common(m)
    m.add_argument("--vary", action="append", default=[], metavar="NAME=uniform:A:B|normal:MU:SIGMA")
    m.add_argument("--runs", type=whole_arg(1), default=100, metavar="N", help="draws per variant")
    m.add_argument("--seed", type=whole_arg(0), default=0, metavar="S", help="random seed (same seed, same draws)")
    m.add_argument("--compare", action="append", default=[], metavar="NAME=V1,V2",
                   help="variants run on the same draws (paired); the first value is the baseline")
    return {"sweep": cmd_sweep, "montecarlo": cmd_montecarlo}


def add_map_arguments(a: argparse.ArgumentParser) -> None:
    a.add_argument("--map", action="append", default=[], metavar="NAME=START:STOP:N,NAME=START:STOP:N",
                   help="stability map from the eigenvalues over a 1-3 parameter grid")
    a.add_argument("--workers", type=whole_arg(1), default=None, metavar="N", help="local workers for --map")
    budget.add_argument(a)


# ---------------------------------------------------------------------------------- helpers
def _check_duration(d: float | None) -> None:
    if d is not None and not (math.isfinite(d) and 0 < d <= 600):
        raise ParamError(f"--duration must be a number of seconds in (0, 600], got {d}")


def _default_out(kind: str, preset: str) -> Path:
    return Path(f"{kind}-{Path(preset).stem}-{datetime.now().strftime('%Y%m%d-%H%M%S')}")


def _check_metrics(wanted: Sequence[str], row: dict) -> list[str]:
    for m in wanted:
        if m not in row:
            close = difflib.get_close_matches(m, list(row), n=3, cutoff=0.5)
            hint = f" (did you mean {', '.join(close)}?)" if close else " (see `maglev simulate PRESET --json`)"
            raise ParamError(f"--metric {m}: no such report path{hint}")
    return list(dict.fromkeys(["stable", "touchdown", *wanted]))


def _setup(args, varied: Sequence[str]):
    """Shared start of sweep and montecarlo: preset, values, duration, output folder, backend."""
    from ..cli import resolve

    preset, system, values = resolve(args.preset, args.set)
    spec.check_disjoint(("--set", [a.partition("=")[0].strip() for a in args.set]), ("the study", varied))
    _check_duration(args.duration)
    if args.resume and args.out is None:
        raise ParamError("--resume needs --out DIR (the folder of the interrupted study)")
    return preset, system, values


def _plan_workers(args, system, values, settings, duration_s, point_bytes: float | None = None) -> int | None:
    """The local workers a study starts (None: on a Dask cluster), checked against the memory
    ceiling per worker and in total before anything starts (maglev_core/budget.py)."""
    from .backends import forks, local_workers

    point = budget.largest_point_bytes(system, values, settings, duration_s) if point_bytes is None else point_bytes
    if getattr(args, "scheduler", None):
        budget.check_study(point, 0, args.max_memory)
        return None
    n = local_workers(args.workers, len(settings))
    # a forked worker shares the parent's imports; a spawned one imports everything again
    worker = budget.FORKED_WORKER_BYTES if forks() else budget.BASE_BYTES
    return budget.check_study(point, n, args.max_memory, fewer_ok=args.workers is None, worker_bytes=worker)


def _open_backend(args, workers: int | None):
    from .backends import make_backend

    return make_backend(args.workers if args.scheduler else workers, args.scheduler)


def _run_study(args, kind, preset, system, values, settings, metric_paths, spec_dict, after=None,
               check_also: Sequence[str] = ()):
    """Connect, warm up, check metrics, create the folder, run; then ``after(backend, outcome)``
    on the same workers. Returns (out, outcome, columns, what ``after`` returned)."""
    workers = _plan_workers(args, system, values, settings, args.duration)
    out = args.out or _default_out(kind, preset.name)
    results.prepare_dir(out, args.resume)
    backend = _open_backend(args, workers)  # an unreachable scheduler fails here, before any file
    extra = None
    try:
        first = engine.warm_up(preset.system, {**values, **settings[0]}, args.duration)
        columns = _check_metrics(metric_paths, first)
        _check_metrics(check_also, first)
        backend.prepare(preset.system, {**values, **settings[0]}, args.duration)
        done = results.start_dir(out, spec_dict, args.resume)
        journal = results.Journal(out / results.JOURNAL)
        try:
            from .runner import execute

            outcome = execute(engine.run_batch, backend, preset.system, values, settings, args.duration,
                              done=done, journal=journal, desc=kind)
        finally:
            journal.close()
        if after is not None and outcome.complete:
            extra = after(backend, outcome)
    finally:
        backend.close()
    if not metric_paths:
        columns = results.columns_of(outcome.rows, columns)
    return out, outcome, columns, extra


def _interrupted(out: Path, outcome) -> int:
    n_done = sum(r is not None for r in outcome.rows)
    print(f"maglev: interrupted: {n_done} of {len(outcome.rows)} points kept in {out} (marked incomplete); "
          f"continue with --resume --out {out}", file=sys.stderr)
    return 130


# ------------------------------------------------------------------------------------ sweep
def cmd_sweep(args) -> int:
    from ..systems import get_system

    space = get_system(_preset_system(args.preset)).space
    axes = spec.parse_axes(space, args.grid)
    preset, system, values = _setup(args, [a.name for a in axes])
    settings = spec.grid_points(axes)
    if args.color is not None and args.color not in args.metric and args.metric:
        args.metric.append(args.color)
    spec_dict = {"kind": "sweep", "preset": preset.name, "system": preset.system, "base": values,
                 "grid": [[a.name, list(a.values)] for a in axes], "duration_s": args.duration,
                 "metrics": list(args.metric)}
    shape = [len(a.values) for a in axes]
    after = (lambda backend, outcome: _linear_map(backend, preset.system, values, settings, shape, outcome.rows)) \
        if len(axes) == 2 else None
    out, outcome, columns, linear = _run_study(args, "sweep", preset, system, values, settings,
                                               args.metric, spec_dict, after,
                                               check_also=[args.color] if args.color else [])
    _write_sweep(out, preset, axes, settings, outcome, columns, spec_dict, linear, args.color, values)
    if not outcome.complete:
        return _interrupted(out, outcome)
    n = len(settings)
    n_stable = sum(bool(r.get("stable")) for r in outcome.rows)
    print(f"sweep {preset.name}: {n} points ({' × '.join(map(str, shape))}) in {outcome.elapsed_s:.1f} s "
          f"on {outcome.backend} ({outcome.ran / max(outcome.elapsed_s, 1e-9):.0f} runs/s); "
          f"{n_stable} stable, {sum(bool(r.get('touchdown')) for r in outcome.rows)} touchdown")
    print(f"wrote {out}/{results.CSV_NAME}, {results.NC_NAME}, {results.SUMMARY}"
          + (", map.png" if len(axes) == 2 else ""))
    return 0


def _preset_system(name: str) -> str:
    from ..presets import load_preset

    return load_preset(name).system


def _row_groups(shape: Sequence[int]) -> list[list[int]]:
    """Batches along the last axis (only it varies inside a batch: the linear map reuses loops)."""
    n_last = shape[-1]
    total = int(np.prod(shape))
    return [list(range(i, i + n_last)) for i in range(0, total, n_last)]


def _linear_map(backend, system: str, values, settings, shape, rows=None) -> dict | None:
    """The linear stability margin at every grid point, on the sweep's own workers.

    The bearing's report already carries issue 8's verdict of the loop as simulated
    (``verdict.level``): then the stable/unstable side is read from it (margin ∓0.5, the same
    as :mod:`.stability` gives), at no cost."""
    from .runner import execute

    t0 = time.perf_counter()
    if rows is not None and all(r is not None and "verdict.level" in r for r in rows):
        margin = np.array([0.5 if r["verdict.level"] == "unstable" else -0.5 for r in rows])
        lin_rows = [{"linear.margin": float(m), "linear.stable": bool(m < 0)} for m in margin]
        return {"margin": margin.reshape(shape), "rows": lin_rows, "elapsed_s": time.perf_counter() - t0}
    outcome = execute(engine.map_batch, backend, system, values, settings, None, desc="linear map",
                      groups=_row_groups(shape))
    if not outcome.complete:
        return None
    margin = np.array([r["linear.margin"] for r in outcome.rows], dtype=float)
    return {"margin": margin.reshape(shape), "rows": outcome.rows, "elapsed_s": outcome.elapsed_s}


def _write_sweep(out, preset, axes, settings, outcome, columns, spec_dict, linear, color, values) -> None:
    from ..systems import get_system

    rows = outcome.rows
    space = get_system(preset.system).space
    names = [a.name for a in axes]
    merged = rows
    cols = list(columns)
    if linear is not None:
        merged = [None if r is None else {**r, **lr} for r, lr in zip(rows, linear["rows"])]
        cols += ["linear.margin", "linear.stable"]
    results.atomic_write(out / results.CSV_NAME, results.csv_text(settings, names, merged, cols))
    shape = [len(a.values) for a in axes]
    coords = {a.name: (a.name, np.array(a.values, dtype=float if space[a.name].kind in ("float", "int") else object),
                       {"units": space[a.name].unit}) for a in axes}
    coords = {k: (v[0], v[1] if v[1].dtype != object else v[1].astype(str), v[2]) for k, v in coords.items()}
    results.write_netcdf(out / results.NC_NAME, names, shape, coords, merged, cols, {},
                         {"preset": preset.name, "system": preset.system, "complete": outcome.complete,
                          "spec": spec_dict})
    summary = {"kind": "sweep", "preset": preset.name, "system": preset.system, "complete": outcome.complete,
               "n_points": len(rows), "n_done": sum(r is not None for r in rows),
               "elapsed_s": outcome.elapsed_s, "backend": outcome.backend, "grid": spec_dict["grid"],
               "columns": cols}
    done = [r for r in rows if r is not None]
    summary["stable_count"] = sum(bool(r.get("stable")) for r in done)
    summary["touchdown_count"] = sum(bool(r.get("touchdown")) for r in done)
    if linear is not None:
        lin = linear["margin"].ravel() < 0
        sim = np.array([bool(r.get("stable")) for r in rows])
        summary["linear"] = {"stable_count": int(lin.sum()), "agree_with_simulation": int((lin == sim).sum()),
                             "elapsed_s": linear["elapsed_s"]}
    results.atomic_write(out / results.SUMMARY, results.json_text(summary))
    if len(axes) == 2 and outcome.complete and all(space[n].kind in ("float", "int") for n in names):
        path = color or next((c for c in columns if c not in ("stable", "touchdown")
                              and results.numeric_column(rows, c) is not None), "stable")
        value = results.numeric_column(rows, path).reshape(shape)
        from .heatmap import draw

        x, y = (np.array(a.values, dtype=float) for a in axes)
        cur = (float(values[names[0]]), float(values[names[1]]))
        draw(out / "map.png", names, [space[n].label for n in names], x, y, value, path,
             results.numeric_column(rows, "stable").reshape(shape),
             results.numeric_column(rows, "touchdown").reshape(shape),
             None if linear is None else linear["margin"],
             f"{preset.name}: {path} over {names[0]} × {names[1]}", cur)


# ------------------------------------------------------------------------------- montecarlo
def _variant_label(v: dict) -> str:
    return ",".join(f"{k}={_fmt(x)}" for k, x in v.items()) or "base"


def _fmt(x: Any) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    return f"{x:g}" if isinstance(x, float) else str(x)


def cmd_montecarlo(args) -> int:
    from ..systems import get_system

    space = get_system(_preset_system(args.preset)).space
    dists = [spec.parse_distribution(space, item) for item in args.vary]
    if not dists:
        raise ParamError("give at least one --vary NAME=uniform:A:B|normal:MU:SIGMA")
    if len({d.name for d in dists}) < len(dists):
        raise ParamError("--vary names a parameter twice")
    runs = spec.parse_runs(args.runs)
    variants = spec.parse_variants(space, args.compare)
    varied = [d.name for d in dists]
    spec.check_disjoint(("--vary", varied), ("--compare", list(variants[0])))
    preset, system, values = _setup(args, varied + list(variants[0]))
    draws, clipped = spec.draw_values(dists, runs, args.seed)
    settings = [{**d, **v} for v in variants for d in draws]
    spec_dict = {"kind": "montecarlo", "preset": preset.name, "system": preset.system, "base": values,
                 "vary": [d.text() for d in dists], "runs": runs, "seed": args.seed,
                 "variants": variants, "duration_s": args.duration, "metrics": list(args.metric)}
    out, outcome, columns, _ = _run_study(args, "montecarlo", preset, system, values, settings,
                                          args.metric, spec_dict)
    labels = [_variant_label(v) for v in variants]
    table = summarize(outcome.rows, columns, labels, runs)
    _write_montecarlo(out, preset, dists, draws, clipped, variants, labels, settings, outcome, columns,
                      spec_dict, table)
    if not outcome.complete:
        return _interrupted(out, outcome)
    print(format_table(table, labels, runs, args.seed, outcome))
    print(f"wrote {out}/{results.CSV_NAME}, {results.NC_NAME}, {results.SUMMARY}")
    return 0


def summarize(rows: Sequence[dict | None], columns: Sequence[str], labels: Sequence[str], runs: int) -> dict:
    """Per metric: per variant statistics, and each variant's paired difference to the first."""
    from . import stats
    out: dict[str, Any] = {}
    for c in columns:
        col = results.numeric_column(rows, c)
        if col is None:
            continue
        is_flag = all(isinstance(r.get(c), bool) for r in rows if r is not None and r.get(c) is not None)
        per = col.reshape(len(labels), runs)
        entry = {"kind": "rate" if is_flag else "value", "variants": {}, "paired": {}}
        for lab, x in zip(labels, per):
            entry["variants"][lab] = stats.rate(x) if is_flag else stats.describe(x)
        for lab, x in zip(labels[1:], per[1:]):
            entry["paired"][f"{lab} − {labels[0]}"] = stats.paired(per[0], x)
        out[c] = entry
    return out


def format_table(table: dict, labels: Sequence[str], runs: int, seed: int, outcome) -> str:
    lines = [f"{runs} draws × {len(labels)} variant(s), seed {seed}, {outcome.elapsed_s:.1f} s on "
             f"{outcome.backend}; 95 % intervals"]
    for path, e in table.items():
        lines.append(path)
        for lab, s in e["variants"].items():
            if e["kind"] == "rate":
                lines.append(f"  {lab:<28} rate {s['rate']:.4g} [{s['ci95'][0]:.4g}, {s['ci95'][1]:.4g}]"
                             f" ({s['count']}/{s['n']})")
            else:
                lines.append(f"  {lab:<28} mean {s['mean']:.5g} [{s['ci95'][0]:.5g}, {s['ci95'][1]:.5g}]"
                             f" std {s['std']:.3g}  q05/50/95 {s['q05']:.4g} / {s['q50']:.4g} / {s['q95']:.4g}"
                             f"  (n {s['n']})")
        for name, p in e["paired"].items():
            lines.append(f"  paired {name}: {p['verdict']} (n {p['n']})")
    return "\n".join(lines)


def _write_montecarlo(out, preset, dists, draws, clipped, variants, labels, settings, outcome, columns,
                      spec_dict, table) -> None:
    runs = len(draws)
    rows = outcome.rows
    names = [d.name for d in dists] + [k for k in variants[0] if k not in {d.name for d in dists}]
    index_cols = {"variant": [labels[i // runs] for i in range(len(settings))],
                  "run": [i % runs for i in range(len(settings))]}
    results.atomic_write(out / results.CSV_NAME, results.csv_text(settings, names, rows, columns, index_cols))
    coords = {"variant": ("variant", np.array(labels, dtype=str)), "run": ("run", np.arange(runs))}
    extra = {d.name: (("run",), np.array([float(s[d.name]) for s in draws])) for d in dists}
    results.write_netcdf(out / results.NC_NAME, ["variant", "run"], [len(labels), runs], coords, rows, columns,
                         extra, {"preset": preset.name, "system": preset.system, "complete": outcome.complete,
                                 "spec": spec_dict})
    summary = {"kind": "montecarlo", "preset": preset.name, "system": preset.system,
               "complete": outcome.complete, "runs": runs, "seed": spec_dict["seed"], "vary": spec_dict["vary"],
               "clipped_draws": clipped, "variants": labels, "n_points": len(rows),
               "n_done": sum(r is not None for r in rows), "elapsed_s": outcome.elapsed_s,
               "backend": outcome.backend, "stats": table}
    results.atomic_write(out / results.SUMMARY, results.json_text(summary))


# ----------------------------------------------------------------------------- analyze --map
_SPLIT = re.compile(r",(?=\s*[A-Za-z_][A-Za-z0-9_]*\s*=)")


def cmd_analyze_map(args) -> int:
    import json

    from ..cli import json_ready, resolve
    from .backends import LocalBackend
    from .runner import execute

    preset, system, values = resolve(args.preset, args.set)
    items = [part for m in args.map for part in _SPLIT.split(m)]
    axes = spec.parse_axes(system.space, items)
    if args.plots is not None:      # before the work: a folder that accepts files (or a new one)
        check_folder(args.plots, "--plots")
    settings = spec.grid_points(axes)
    shape = [len(a.values) for a in axes]
    t0 = time.perf_counter()
    # a point of the map is a linear analysis: a few MB, the workers' own memory is what counts
    backend = LocalBackend(_plan_workers(args, system, values, settings, None, point_bytes=0.0))
    try:
        backend.prepare(preset.system, values, None)
        outcome = execute(engine.map_batch, backend, preset.system, values, settings, None, desc="linear map",
                          groups=_row_groups(shape))
    finally:
        backend.close()
    if not outcome.complete:
        print("maglev: interrupted", file=sys.stderr)
        return 130
    margin = np.array([r["linear.margin"] for r in outcome.rows]).reshape(shape)
    report = {"preset": preset.name, "system": preset.system,
              "map": {"axes": [[a.name, list(a.values)] for a in axes], "margin": margin,
                      "stable": margin < 0, "stable_fraction": float(np.mean(margin < 0)),
                      "elapsed_s": time.perf_counter() - t0}}
    if args.plots is not None and len(axes) == 2:
        try:
            args.plots.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ParamError(f"--plots: cannot create {args.plots}: {exc.strerror or exc}") from None
        from .heatmap import draw

        x, y = (np.array(a.values, dtype=float) for a in axes)
        stable = (margin < 0).astype(float)
        draw(args.plots / "stability_map.png", [a.name for a in axes], [system.space[a.name].label for a in axes],
             x, y, np.clip(margin, -1.0, 1.0), "linear margin max|z| − 1", np.ones_like(stable),
             np.zeros_like(stable), margin, f"{preset.name}: linear stability map",
             (float(values[axes[0].name]), float(values[axes[1].name])))
    if args.json:
        print(json.dumps(json_ready(report), allow_nan=False))
    else:
        print(f"{preset.name}: linear stability map over {' × '.join(a.name for a in axes)} "
              f"({' × '.join(map(str, shape))} points, {report['map']['elapsed_s']:.1f} s): "
              f"{100 * report['map']['stable_fraction']:.1f} % stable")
        if len(axes) == 2:
            a, b = axes
            for i, va in enumerate(a.values):
                cells = "".join("#" if margin[i, j] < 0 else "." for j in range(len(b.values)))
                print(f"  {a.name}={_fmt(va):>10} {cells}")
            print(f"  ('#' stable, '.' unstable; columns {b.name} {_fmt(b.values[0])} … {_fmt(b.values[-1])})")
    return 0
