"""Beside the table's payload slider: how much the magnets can lift at the current limit
(``maglev_core.table.payload``, from the force law of eq. 1), and a warning beyond it."""

from __future__ import annotations

from typing import Any

import viser

from maglev_core.table.payload import liftoff_payload_kg, max_payload_kg

from .labels import chip


class PayloadNote:
    def __init__(self, gui: viser.GuiApi, folder: Any, slider: Any):
        with folder:
            self.text = gui.add_markdown("", order=slider.order + 0.01)
        self._key: tuple | None = None

    def update(self, values: dict) -> None:
        """Sim thread: rewrite when a value it depends on changed."""
        key = tuple(values[k] for k in ("payload_kg", "current_limit_A", "mass_kg", "bias_upper_A", "bias_lower_A",
                                        "gap_mm", "stop_gap_mm", "step_mm", "turns", "pole_area_cm2"))
        if key == self._key:
            return
        self._key = key
        lift, hold = liftoff_payload_kg(values), max_payload_kg(values)
        below_mm = float(values["gap_mm"]) - float(values["stop_gap_mm"])   # where the stops hold the table
        from_stops = max_payload_kg(values, -below_mm * 1e-3)
        p = float(values["payload_kg"])
        line = (f"At the current limit ({values['current_limit_A']:g} A) the magnets hold **≤ {lift:.1f} kg** of "
                f"payload where a run starts (levitating {abs(values['step_mm']):g} mm below the nominal gap) and "
                f"≤ {hold:.1f} kg at the nominal gap; from the stops ({below_mm:g} mm below the gap) they lift "
                f"only ≤ {from_stops:.1f} kg (eq. 1; a step or push needs current on top).")
        if p > hold:
            line = (f"{chip('red', 'TOO HEAVY')} {p:g} kg cannot be held even at the nominal gap: after a reset "
                    "the table rests on its stops. " + line)
        elif p > lift:
            line = (f"{chip('orange', 'CANNOT LIFT OFF')} {p:g} kg: after a reset the table sinks onto its stops "
                    "and stays there. " + line)
        self.text.content = line
