"""ISO 14839-3 (Mechanical vibration — Vibration of rotating machinery equipped with active
magnetic bearings — Part 3: Evaluation of stability margin, 2006): the evaluation zones of the
peak of the closed loop's sensitivity function |S(jω)| — peak magnitude below 3 (9.5 dB) zone A,
below 4 (12 dB) zone B, below 5 (14 dB) zone C, above that zone D.

A module of its own, with no imports, so the dashboard can label its chart with the limits
without importing :mod:`maglev_core.analysis` (the analysis runs in child processes).
"""

from __future__ import annotations

#: the zone limits on the sensitivity peak, dB: (zone, upper limit) in order; above the last, "D"
ZONES = (("A", 9.5), ("B", 12.0), ("C", 14.0))


def iso_zone(peak_db: float) -> str:
    """ISO 14839-3 zone A–D of a sensitivity peak in dB."""
    for name, limit in ZONES:
        if peak_db < limit:
            return name
    return "D"


def zones_text() -> str:
    """The limits as a reader sees them: 'A < 9.5 dB, B < 12 dB, C < 14 dB, D above'."""
    return ", ".join(f"{name} < {limit:g} dB" for name, limit in ZONES) + ", D above"
