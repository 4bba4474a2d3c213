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
