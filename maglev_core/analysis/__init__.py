"""Linear analysis of the Maglev Lab systems with python-control and scipy (issue 5).

``analyze(system, values, plots_dir=None) -> dict`` is what ``maglev analyze`` prints.
For the dashboard: :func:`kg_root_locus`; the stability verdict is
:func:`maglev_core.analysis.bearing.verdict.verdict` (one for the dashboard, the reports and the CLI).

Packages and modules:

``bearing/``     the Xu 2017 bearing (loops, frequency responses, ranges, locus, margins, verdict, ...)
``table/``       the Hu 2009 table (per-axis loops, K_p–K_d map, margins)
``rotor/``       the whole Xu 2017 rotor (4-DOF closed loop, Campbell diagram, 1× response)
``common``       helpers both use, written once (dB, margins of a loop response, ISO zone,
                 stable gain interval, mode table)
``figure``       saving PNG figures (``--plots DIR``)
"""

from __future__ import annotations

import importlib
from pathlib import Path
from typing import Any, Mapping

from ..atomic import check_folder
from ..params import ParamError

__all__ = ["analyze", "kg_root_locus"]


def __getattr__(name: str):
    """``kg_root_locus`` on first use: importing this package (the verdict that every bearing
    scenario runs lives below it) does not import python-control."""
    if name == "kg_root_locus":
        from .bearing.root_locus import kg_root_locus

        return kg_root_locus
    raise AttributeError(name)

#: system name -> module (relative to this package) whose ``report(values, plots_dir)`` analyses it
REPORTS = {"bearing": ".bearing.report", "table": ".table.report", "rotor": ".rotor"}


def analyze(system: str, values: Mapping[str, Any], plots_dir: Path | str | None = None) -> dict:
    """Linear analysis report of ``system`` ("bearing" or "table") at ``values`` (JSON-ready)."""
    if plots_dir is not None:
        plots_dir = Path(plots_dir)
        check_folder(plots_dir, "--plots")      # before the work: a folder that accepts files
        try:
            plots_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ParamError(f"--plots: cannot create {plots_dir}: {exc.strerror}") from None
    if system not in REPORTS:
        raise ParamError(f"no linear analysis for system {system!r}")
    return importlib.import_module(REPORTS[system], __name__).report(dict(values), plots_dir)
