"""The ``maglev`` command line.

``maglev presets``                       list presets with one-line descriptions
``maglev params PRESET``                 every parameter: value, unit, range, help
``maglev simulate PRESET [--set N=V] [--duration S] [--csv FILE] [--json]``
``maglev analyze PRESET [--set N=V] [--json] [--plots DIR]``
``maglev report PRESET [--set N=V] --format html|json|pdf [-o FILE]``   the standards report (docs/report.md)
``maglev dashboard [--host H] [--port P] [--preset NAME]``
``maglev sweep PRESET --grid N=A:B:K …`` / ``maglev montecarlo PRESET --vary …`` (docs/sweeps.md)

Every user error (unknown preset or parameter, bad value, broken preset file, unwritable
output) is one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any, Sequence

from . import budget
from .atomic import OutputError, atomic_write, check_writable
from .messages import one_line
from .numbers import number_arg, whole_arg
from .params import ParamError, parse_assignments
from .presets import PresetError, load_preset, preset_names
from .setup_file import csv_header
from .sweep import cli as sweep_cli
from .systems import get_system

EXIT_USAGE = 2


class UsageError(Exception):
    """Raised for any user error; main() prints it as one line and exits with code 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse's own errors: one line, exit 2
        raise UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="maglev", description="Maglev Lab: magnetic bearing and maglev table simulations.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    sub.add_parser("presets", help="list presets")

    p = sub.add_parser("params", help="list the parameters of a preset with units and ranges")
    p.add_argument("preset", nargs="?")
    p.add_argument("--markdown", action="store_true", help="print Markdown tables")
    p.add_argument("--doc", action="store_true", help="print docs/parameters.md for all reference presets")

    s = sub.add_parser("simulate", help="run a preset's scenario headless")
    s.add_argument("preset", help="preset name (see `maglev presets`), a .toml file, or a .csv a run was saved to")
    s.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="override a parameter")
    s.add_argument("--duration", type=number_arg, default=None, metavar="S", help="simulated time, s")
    s.add_argument("--csv", type=Path, default=None, metavar="FILE", help="write the traces as CSV")
    s.add_argument("--json", action="store_true", help="print one JSON object instead of a summary")
    budget.add_argument(s)

    a = sub.add_parser("analyze", help="linear analysis (python-control) of a preset")
    a.add_argument("preset")
    a.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    a.add_argument("--json", action="store_true")
    a.add_argument("--plots", type=Path, default=None, metavar="DIR", help="write PNG figures here")
    sweep_cli.add_map_arguments(a)

    r = sub.add_parser("report", help="standards report: ISO 14839-3, API 617, the paper's claims (docs/report.md)")
    r.add_argument("preset", help="preset name, a .toml file, or a .csv a run was saved to")
    r.add_argument("--set", action="append", default=[], metavar="NAME=VALUE", help="override a parameter")
    r.add_argument("--format", choices=("html", "json", "pdf"), default="html", help="default: html")
    r.add_argument("-o", "--output", type=Path, default=None, metavar="FILE",
                   help="write here (default: standard output; a PDF needs a file)")

    d = sub.add_parser("dashboard", help="start the browser dashboard")
    d.add_argument("--host", default="127.0.0.1", help="bind address (default 127.0.0.1: this machine only)")
    d.add_argument("--port", type=whole_arg(), default=8080, help="0: any free port; a busy port is an error")
    d.add_argument("--next-free-port", action="store_true", help="if --port is busy, serve on the next free one")
    d.add_argument("--allow-origin", action="append", default=[], metavar="URL",
                   help="also accept pages from this origin, e.g. http://myhost:8080 (a reverse proxy)")
    d.add_argument("--preset", default=None, help="preset to open (default: xu2017)")
    d.add_argument("--present", action="store_true",
                   help="presentation mode: large charts and text, dark theme (a toggle in the page too)")
    COMMANDS.update(sweep_cli.register(sub))  # sweep, montecarlo (maglev_core/sweep/)
    return parser


def resolve(preset_name: str, assignments: Sequence[str]):
    """Load a preset and apply ``--set`` overrides. Returns (preset, system, values)."""
    preset = load_preset(preset_name)
    system = get_system(preset.system)
    values = {**preset.values, **parse_assignments(system.space, assignments)}
    return preset, system, values


def json_ready(obj: Any) -> Any:
    """Convert NumPy scalars/arrays and tuples for json; non-finite floats become None."""
    if isinstance(obj, dict):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if hasattr(obj, "tolist"):
        return json_ready(obj.tolist())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _summary_lines(obj: Any, indent: str = "") -> list[str]:
    lines = []
    for key, value in obj.items():
        if (isinstance(value, list) and value and all(isinstance(r, dict) for r in value)
                and all(list(r) == list(value[0]) for r in value)):
            lines.append(f"{indent}{key}:")
            lines.extend(_table_lines(value, indent + "  "))
        elif isinstance(value, dict):
            lines.append(f"{indent}{key}:")
            lines.extend(_summary_lines(value, indent + "  "))
        elif isinstance(value, float):
            lines.append(f"{indent}{key}: {value:.6g}")
        else:
            lines.append(f"{indent}{key}: {value}")
    return lines


def _cell(x: Any) -> str:
    return f"{x:.6g}" if isinstance(x, float) else ("–" if x is None else str(x))


def _table_lines(rows: list[dict], indent: str) -> list[str]:
    """A list of same-keyed dicts (a mode table of poles) as an aligned text table."""
    keys = list(rows[0])
    cells = [keys] + [[_cell(r.get(k)) for k in keys] for r in rows]
    width = [max(len(c[j]) for c in cells) for j in range(len(keys))]
    return [indent + "  ".join(c[j].rjust(width[j]) for j in range(len(keys))) for c in cells]


def write_csv(path: Path, traces: dict, header: str = "") -> None:
    """All traces as CSV, written atomically (maglev_core.atomic): the complete file or none."""
    names = list(traces)
    columns = [traces[n] for n in names]
    try:
        with atomic_write(path, "w", newline="", encoding="utf-8") as fh:
            fh.write(header)          # comment lines: version, preset, every value (setup_file.py)
            writer = csv.writer(fh)
            writer.writerow(names)
            for row in zip(*columns):
                writer.writerow([f"{v:.9g}" for v in row])
    except OutputError as exc:
        raise UsageError(str(exc)) from None


def cmd_presets(args) -> int:
    for name in preset_names():
        preset = load_preset(name)
        print(f"{name:<22} [{preset.system}] {preset.description}")
    return 0


def params_table(preset_name: str, markdown: bool = False) -> str:
    """Every parameter of a preset's system with the preset's value, unit, range and help."""
    preset = load_preset(preset_name)
    space = get_system(preset.system).space
    lines = []
    for group, params in space.groups().items():
        if markdown:
            lines += ["", f"**{group}**", "", "| name | value | unit | range | live | meaning |",
                      "|---|---|---|---|---|---|"]
        else:
            lines.append(f"[{group}]")
        for p in params:
            value = preset.values[p.name]
            if markdown:
                live = "yes" if p.live else "on reset"
                lines.append(f"| `{p.name}` | {value} | {p.unit} | {p.range_text()} | {live} | {p.help} |")
            else:
                lines.append(f"  {p.name:<28} {str(value):<12} {p.unit:<10} {p.range_text():<22} {p.help}")
    return "\n".join(lines)


#: the reference presets whose tables make docs/parameters.md
REFERENCE_PRESETS = ("xu2017", "hu2009")


def parameters_doc() -> str:
    """The text of docs/parameters.md, generated from the parameter declarations."""
    parts = ["# Parameters", "",
             "Generated from the declarations in `maglev_core/*/params.py` and the reference presets "
             "by `maglev params --doc > docs/parameters.md`; a test keeps it current. "
             "\"live\" parameters take effect at the next simulated sample; the others on reset."]
    for name in REFERENCE_PRESETS:
        preset = load_preset(name)
        parts += ["", f"## `{name}` ({preset.system})", "", preset.description, params_table(name, markdown=True)]
    return "\n".join(parts) + "\n"


def cmd_params(args) -> int:
    if args.doc:
        print(parameters_doc(), end="")
    elif args.preset is None:
        raise UsageError("params needs a preset name (see `maglev presets`) or --doc")
    else:
        print(params_table(args.preset, markdown=args.markdown))
    return 0


def _emit(preset, report: dict, as_json: bool) -> int:
    """Print a report (with the preset's name and system first) as JSON or as a summary."""
    report = json_ready({"preset": preset.name, "system": preset.system, **report})
    print(json.dumps(report, allow_nan=False) if as_json else "\n".join(_summary_lines(report)))
    return 0


def cmd_simulate(args) -> int:
    preset, system, values = resolve(args.preset, args.set)
    if args.duration is not None and not (math.isfinite(args.duration) and 0 < args.duration <= 600):
        raise UsageError(f"--duration must be a number of seconds in (0, 600], got {args.duration}")
    if args.csv is not None:
        check_writable(args.csv)          # before the run, not after it
    budget.check(system, values, args.duration, args.max_memory)
    traces, report = system.run_scenario(values, args.duration)
    if args.csv is not None:
        write_csv(args.csv, traces, csv_header(preset.system, preset.name, values))
    return _emit(preset, report, args.json)


def cmd_analyze(args) -> int:
    from .analysis import analyze  # noqa: PLC0415 (python-control import is slow; only here)

    if args.map:
        return sweep_cli.cmd_analyze_map(args)
    from .analysis import common  # noqa: PLC0415

    preset, system, values = resolve(args.preset, args.set)
    t0 = time.monotonic()

    def say(stage: str, end: str = "…") -> None:
        print(f"maglev analyze: [{time.monotonic() - t0:5.1f} s] {stage}{end}", file=sys.stderr, flush=True)

    common.PROGRESS = say          # the long reports say what they are doing, on stderr
    try:
        report = analyze(preset.system, values, plots_dir=args.plots)
    finally:
        common.PROGRESS = None
    say(f"done in {time.monotonic() - t0:.1f} s", end="")
    return _emit(preset, report, args.json)


def cmd_report(args) -> int:
    from . import report  # noqa: PLC0415 (python-control, matplotlib: only here)

    if args.format == "pdf" and args.output is None:
        raise UsageError("--format pdf needs -o FILE (a PDF is not written to a terminal)")
    if args.output is not None:
        check_writable(args.output)          # before the work, not after it
    preset, system, values = resolve(args.preset, args.set)
    overrides = {k: values[k] for k in parse_assignments(system.space, args.set)}
    t0 = time.monotonic()

    def say(stage: str) -> None:
        print(f"maglev report: [{time.monotonic() - t0:5.1f} s] {stage}…", file=sys.stderr, flush=True)

    rep = report.report_dict(preset.name, preset.system, values, overrides, progress=say)
    data = report.render(rep, args.format, progress=say)
    if args.output is None:
        sys.stdout.write(data.decode("utf-8"))
    else:
        try:
            with atomic_write(args.output, "wb") as fh:
                fh.write(data)
        except OutputError as exc:
            raise UsageError(str(exc)) from None
    print(f"maglev report: [{time.monotonic() - t0:5.1f} s] done"
          + (f": {args.output} ({len(data) / 1024:.0f} kB)" if args.output is not None else ""), file=sys.stderr)
    return 0


LOCAL_HOSTS = ("127.0.0.1", "localhost", "::1")


def cmd_dashboard(args) -> int:
    if not 0 <= args.port <= 65535:
        raise UsageError(f"--port must be 0 … 65535, got {args.port}")
    # the address first (socket only, no viser): a busy port or foreign address is one line at once
    from app.binding import BindError, choose_port  # noqa: PLC0415 (keeps viser out of maglev_core)

    try:
        choose_port(args.host, args.port, args.next_free_port)
    except BindError as exc:
        raise UsageError(str(exc)) from None
    if args.preset is not None:
        load_preset(args.preset)  # a bad name or file is reported before the server starts
    if args.host not in LOCAL_HOSTS:
        print(f"maglev: note: serving on {args.host}: other machines on that network can open the dashboard",
              file=sys.stderr)
    from app.server import serve_cli  # noqa: PLC0415

    return serve_cli(args, UsageError)


COMMANDS = {
    "presets": cmd_presets,
    "params": cmd_params,
    "simulate": cmd_simulate,
    "analyze": cmd_analyze,
    "report": cmd_report,
    "dashboard": cmd_dashboard,
}


class StdoutError(UsageError):
    """Standard output cannot be written (``maglev … > /dev/full``)."""


class _CheckedStdout:
    """``sys.stdout`` while a command runs: a failed write or flush (a full disk, an I/O error)
    becomes :class:`StdoutError`, one line like every other; a reader that has left
    (BrokenPipeError) is left to :func:`main`'s quiet exit."""

    def __init__(self, stream):
        self._stream = stream

    def _guard(self, fn, *args):
        try:
            return fn(*args)
        except BrokenPipeError:
            raise
        except OSError as exc:
            raise StdoutError(f"cannot write to standard output: {exc.strerror or exc}") from None

    def write(self, text: str):
        return self._guard(self._stream.write, text)

    def flush(self) -> None:
        return self._guard(self._stream.flush)

    def __getattr__(self, name: str):
        return getattr(self._stream, name)


def _stdout_to_devnull() -> None:
    """stdout onto /dev/null, so the interpreter's final flush does not raise again (the recipe
    of Python's signal-module documentation for a closed pipe)."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):   # not a real file (a test's capture): nothing to flush at exit
        pass


def main(argv: Sequence[str] | None = None) -> int:
    if sys.stdout is None:      # `maglev … >&-`: Python starts with no stdout at all
        print("maglev: error: standard output is closed (redirect it to a file or /dev/null)", file=sys.stderr)
        return EXIT_USAGE
    real_stdout, sys.stdout = sys.stdout, _CheckedStdout(sys.stdout)
    try:
        args = build_parser().parse_args(argv)
        code = COMMANDS[args.command](args)
        sys.stdout.flush()      # a closed pipe fails here, inside the handlers below, not at exit
        return code
    except StdoutError as exc:
        print(f"maglev: error: {one_line(exc)}", file=sys.stderr)
        _stdout_to_devnull()
        return EXIT_USAGE
    except (UsageError, ParamError, PresetError, OutputError, budget.BudgetError) as exc:
        print(f"maglev: error: {one_line(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:   # output files are atomic: nothing half-written is left
        print("maglev: interrupted (no partial output written)", file=sys.stderr)
        return 130
    except BrokenPipeError:     # the reader left (`maglev ... | head`): stop quietly, as other tools do
        _stdout_to_devnull()    # 141 = 128 + SIGPIPE
        return 141
    finally:
        sys.stdout = real_stdout


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
