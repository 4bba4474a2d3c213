"""Numbers for people: meaningful digits, and 0 for what the model cannot resolve.

A DC current of 4.3e-17 A or an offset of -1.2e-13 µm is floating-point noise, not a
result; printed raw it reads as a finding. :data:`RESOLUTION` is the smallest magnitude a
figure in that unit can mean in these models (well below the sensor and amplifier noise
the papers quote: 0.1 mA, 1 nm, 1 mW, 0.1 µrad …); below it the page shows 0.
"""

from __future__ import annotations

import math

RESOLUTION = {"A": 1e-4, "mA": 0.1, "µm": 1e-3, "mm": 1e-6, "W": 1e-3, "mrad": 1e-4, "µrad": 0.1, "s": 1e-5,
              "%": 1e-3, "V": 1e-4, "Hz": 1e-3}


def fmt(x: float | None, unit: str, digits: int = 3) -> str:
    """``digits`` significant digits, without exponent notation between 1e-4 and 1e6 (and
    down to the unit's resolution: 7.6e-05 mm is "0.000076 mm", to the nanometre), and ``0``
    below the unit's resolution; ``–`` for a missing or non-finite value."""
    if x is None or not math.isfinite(x):
        return "–"
    res = RESOLUTION.get(unit, 0.0)
    if abs(x) < res:
        return f"0 {unit}".strip()
    if res and abs(x) < 1e-4:   # between the resolution and 1e-4: decimals down to the resolution
        decimals = min(math.ceil(-math.log10(res)), digits - 1 - math.floor(math.log10(abs(x))))
        return f"{f'{x:.{decimals}f}'.replace('-', '−')} {unit}".strip()
    if x == 0 or not 1e-4 <= abs(x) < 1e6:
        text = f"{x:.{digits}g}"
    else:
        decimals = max(0, digits - 1 - math.floor(math.log10(abs(x))))
        text = f"{x:.{decimals}f}"
    return f"{text.replace('-', '−')} {unit}".strip()
