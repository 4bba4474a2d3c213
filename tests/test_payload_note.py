"""The note beside the table's payload input (app/payload_note.py): the limits computed from the
model, and a warning beyond each."""

from __future__ import annotations

import pytest

viser = pytest.importorskip("viser")

from app.payload_note import PayloadNote  # noqa: E402
from maglev_core.presets import load_preset  # noqa: E402
from maglev_core.table.payload import liftoff_payload_kg, max_payload_kg  # noqa: E402


def test_payload_note_states_the_model_limits_and_warns_beyond_them():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        gui = server.gui
        folder = gui.add_folder("mismatch & payload")
        with folder:
            slider = gui.add_text("payload at the centre [kg]", "0.0")
        note = PayloadNote(gui, folder, slider)
        v = dict(load_preset("hu2009").values)
        lift, hold = liftoff_payload_kg(v), max_payload_kg(v)
        note.update(v)
        assert f"≤ {lift:.1f} kg" in note.text.content and f"≤ {hold:.1f} kg" in note.text.content
        assert "CANNOT" not in note.text.content and "TOO HEAVY" not in note.text.content
        note.update({**v, "payload_kg": round(0.5 * (lift + hold), 1)})
        assert "CANNOT LIFT OFF" in note.text.content
        note.update({**v, "payload_kg": round(hold + 1.0, 1)})
        assert "TOO HEAVY" in note.text.content
        note.update({**v, "current_limit_A": 0.4})            # the limits follow the current limit
        assert f"≤ {liftoff_payload_kg({**v, 'current_limit_A': 0.4}):.1f} kg" in note.text.content
        assert note.text.order > slider.order                   # right under the input
    finally:
        server.stop()


@pytest.mark.parametrize("margin_kg, held", [(-0.3, True), (+0.3, False)])
def test_the_note_says_where_the_simulated_table_starts(margin_kg, held):
    """The note's first limit is where a run starts (levitating ``step_mm`` below the gap, not on
    the stops): just below it the simulated table is held there after a reset; just above it it
    sinks onto its stops, ``gap − stop_gap`` below the gap, as the warning says."""
    from maglev_core.table.simulator import Simulator

    v = dict(load_preset("hu2009").values)
    payload = liftoff_payload_kg(v) + margin_kg
    sim = Simulator({**v, "payload_kg": payload})
    z = sim.advance(int(0.3 / sim.dt_s))["z_um"]
    below_um = 1e3 * (v["gap_mm"] - v["stop_gap_mm"])
    if held:
        assert abs(z[-1] + 1e3 * v["step_mm"]) < 5.0, z[-1]
    else:
        assert abs(z[-1] + below_um) < 50.0, z[-1]
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        with server.gui.add_folder("payload") as folder:
            slider = server.gui.add_text("payload at the centre [kg]", "0.0")
        note = PayloadNote(server.gui, folder, slider)
        note.update({**v, "payload_kg": round(payload, 2)})
        text = note.text.content
        assert "off the stops" not in text and f"stops ({below_um / 1e3:g} mm below the gap)" in text
        assert ("CANNOT LIFT OFF" in text and "sinks onto its stops" in text) != held
    finally:
        server.stop()
