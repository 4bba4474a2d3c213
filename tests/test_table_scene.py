"""The table's 3D tilt is drawn as the real tilt times the factor its label states (issue 11:
"the table's tilt and heave magnified ... the exaggeration factor stated on screen"): a tilt too
large for the full factor is drawn with a smaller one, never clipped under an unchanged label."""

from __future__ import annotations

import math

import pytest

viser = pytest.importorskip("viser")

from app.scene_table import TILT_EXTRA, TableFrame, TableScene, tilt_factor  # noqa: E402
from maglev_core.presets import load_preset  # noqa: E402
from servers import free_port  # noqa: E402


def test_tilt_factor_steps_down_to_fit_and_back_up_with_a_margin():
    assert tilt_factor(1000.0, 0.0, 0.0072) == 1000.0
    assert tilt_factor(1000.0, 4.5e-4, 0.0072) == 10.0          # 4.5e-4 m × 10 = 4.5 mm ≤ 7.2 mm; ×20 is not
    assert tilt_factor(1000.0, 7.0e-6, 0.0072, shown=500.0) == 500.0   # ×1000 would fit, but not with 20 %
    assert tilt_factor(1000.0, 5.0e-6, 0.0072, shown=500.0) == 1000.0


def _angle(wxyz) -> float:
    return 2.0 * math.acos(min(1.0, abs(float(wxyz[0]))))


def test_a_large_tilt_is_drawn_times_the_stated_factor_inside_the_gap():
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        values = load_preset("hu2009").values
        scene = TableScene(server, values)
        full = scene.exaggeration * TILT_EXTRA
        small, large = 0.002, 4.0           # mrad of roll: a step's leak, and a push at a corner
        for roll in (small, large):
            scene.update(TableFrame(z_um=0.0, roll_mrad=roll, pitch_mrad=0.0, currents_A=(0.0,) * 4,
                                    in_contact=False, pushing=False))
            text = scene.factor_label.text
            stated = float(text.split("roll/pitch drawn ×")[1].split()[0].replace(",", ""))
            assert _angle(scene.body.wxyz) == pytest.approx(roll * 1e-3 * stated, rel=1e-9), text
            edge = math.sin(_angle(scene.body.wxyz)) * scene.b
            assert edge <= 0.9 * scene.g.drawn_gap, (text, edge)
            if roll == small:
                assert stated == pytest.approx(full) and "lowered" not in text
            else:
                assert stated < full and "lowered" in text
    finally:
        server.stop()
