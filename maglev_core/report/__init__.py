"""The standards report (issue 27): ``maglev report PRESET|FILE [--set …] --format html|json|pdf``
and the dashboard's *report* button (run in its analysis child, app/analysis_worker.py).

``build``      the content (:func:`.build.build`): ISO 14839-3 per axis, margins, ranges, modes
               with API 617 separation margins, the unbalance response against API 617's
               allowable vibration, the paper-claim table — every number from the analysis
``standards``  the limits and their clauses, written once
``claims``     the papers' claims and how each is read from the simulation
``figures``    matplotlib figures (PNG bytes)
``pages``      HTML (base64 PNG), PDF (PdfPages), JSON

Keys of the JSON: docs/report.md.
"""

from __future__ import annotations

import json
from typing import Any, Callable, Mapping

FORMATS = ("html", "json", "pdf")


def report_dict(preset_name: str, system: str, values: Mapping[str, Any], overrides: Mapping[str, Any] | None = None,
                progress: Callable[[str], None] | None = None) -> dict:
    """The report as a JSON-ready dict: ``preset``, ``system``, ``version``, ``overrides``, ``values``
    and the sections of :func:`.build.build`."""
    from .. import __version__
    from ..cli import json_ready  # late: the CLI imports this package
    from .build import build

    body = build(system, values, progress)
    return json_ready({"preset": preset_name, "system": system, "version": __version__,
                       "overrides": dict(overrides or {}), "values": dict(values), **body})


def render(rep: Mapping[str, Any], fmt: str, progress: Callable[[str], None] | None = None) -> bytes:
    """``rep`` (:func:`report_dict`) as ``fmt`` bytes (UTF-8 for html and json)."""
    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {', '.join(FORMATS)}, got {fmt!r}")
    if fmt == "json":
        return (json.dumps(rep, allow_nan=False, ensure_ascii=False, indent=1) + "\n").encode("utf-8")
    from . import figures, pages

    if progress:
        progress("figures")
    figs = figures.figures(rep["system"], rep["values"], rep)
    if fmt == "html":
        return pages.to_html(rep, figs).encode("utf-8")
    return pages.to_pdf(rep, figs)
