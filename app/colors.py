"""Colours of the scene: one palette, and the current -> colour map of the coils."""

from __future__ import annotations

RGB = tuple[int, int, int]

STEEL: RGB = (150, 156, 165)
DARK_STEEL: RGB = (95, 100, 110)
COPPER_IDLE: RGB = (184, 134, 80)
MAGNET: RGB = (170, 60, 160)
ROTOR: RGB = (200, 205, 212)
MARKER: RGB = (250, 200, 40)
SENSOR: RGB = (60, 170, 90)
BACKUP_OK: RGB = (120, 120, 120)
BACKUP_CONTACT: RGB = (235, 40, 30)
TABLE_TOP: RGB = (90, 140, 200)
RAIL: RGB = (110, 110, 118)
PUSH: RGB = (235, 60, 30)

_POSITIVE: RGB = (230, 40, 30)   # current flowing one way: red
_NEGATIVE: RGB = (40, 90, 235)   # the other way: blue


def current_color(current_A: float, full_scale_A: float) -> RGB:
    """Copper at zero current, blending to red (positive) or blue (negative) at full scale."""
    f = max(-1.0, min(1.0, current_A / full_scale_A)) if full_scale_A > 0 else 0.0
    target = _POSITIVE if f >= 0 else _NEGATIVE
    a = abs(f)
    return tuple(int(round((1 - a) * c + a * t)) for c, t in zip(COPPER_IDLE, target))  # type: ignore[return-value]
