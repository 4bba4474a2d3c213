"""Numbers on the page (app/numbers.py): meaningful digits, never floating-point noise and
never exponent notation for a figure the model resolves."""

from __future__ import annotations

import pytest

from app.numbers import fmt


@pytest.mark.parametrize("x, unit, shown", [
    (1.43e-16, "A", "0 A"),                      # issue 11: "i_x DC 1.43e-16 A"
    (-1.22e-13, "µm", "0 µm"),
    (7.64e-05, "mm", "0.000076 mm"),             # a push's final error: 76 nm, was "7.64e−05 mm"
    (-3.2e-06, "mm", "−0.000003 mm"),            # 3 nm, was "−3.2e−06 mm"
    (4.34e-11, "µrad", "0 µrad"),                # the rotor's mean tilt, was "4.34e−11 µrad"
    (-0.000636, "µrad", "0 µrad"),
    (2.5, "µrad", "2.50 µrad"),
    (0.00196, "A", "0.00196 A"),
    (-0.248, "A", "−0.248 A"),
    (13.4, "dB", "13.4 dB"),
])
def test_numbers_are_rounded_to_what_the_model_resolves(x, unit, shown):
    assert fmt(x, unit) == shown


def test_a_unit_without_a_resolution_keeps_its_digits():
    assert fmt(3.2e-7, "1/s") == "3.2e-07 1/s".replace("-", "−")


def test_speed_bands_without_a_trailing_zero():
    from app.stability_panel import bands_text

    assert bands_text([(65.2, 400.0)]) == "65.2–400 Hz"          # was "65.2–400.0 Hz"
    assert bands_text([(239.24, 400.0), (10.0, 20.5), (65.16, 70.0)]) == "239.2–400 Hz, 10–20.5 Hz, 65.2–70 Hz"


def test_the_rotor_tilt_label_has_no_negative_zero():
    from app.scene_rotor import TiltInset

    inset = TiltInset.__new__(TiltInset)   # text() needs only the drawn scale
    inset.scale = 267e-6
    assert "tilt x +0 µrad, y +5 µrad" in inset.text(-0.3, 4.6)   # read "tilt x -0 µrad"
    assert "tilt x -230 µrad" in inset.text(-230.2, 0.0)
