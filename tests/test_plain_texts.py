"""Texts a student reads in plain words (issue 11's walk): the switch-on forecast says what is
switched and when (not "ticking"), a saved setup counts its values in proper English, and no
parameter's help names another parameter by its code name."""

from __future__ import annotations

import re

import pytest

from app.labels import help_text
from maglev_core.analysis.bearing.verdict import switch_on_forecast
from maglev_core.bearing.params import SPACE as BEARING
from maglev_core.presets import load_preset
from maglev_core.rotor.params import SPACE as ROTOR
from maglev_core.setup_file import preset_toml
from maglev_core.table.params import SPACE as TABLE


@pytest.mark.parametrize("live", [True, False])
def test_switch_on_forecast_says_what_is_switched_on_and_when(live):
    v = load_preset("xu2017").values
    text = switch_on_forecast(v, duration_s=0.05, live=live)["text"]
    assert "ticking" not in text and text.startswith("switching C_g + RC on "), text
    assert ("while it runs" in text) == live and ("scheduled" in text) != live, text


@pytest.mark.parametrize("n, words", [(1, "1 value changed"), (2, "2 values changed"), (0, "0 values changed")])
def test_a_saved_setup_counts_its_changed_values_in_words(n, words):
    base = load_preset("xu2017").values
    values = dict(base)
    for k, val in [("kp", 0.55), ("speed_hz", 150.0)][:n]:
        values[k] = val
    text = preset_toml("xu2017", values, base)
    assert "(s)" not in text and f"({words} from xu2017)" in text, text
    assert f'description = "xu2017 with {words.replace(" changed", "")} changed"' in text, text


#: a code name in a help line: lower-case words (digits, dots) and a unit suffix ("runout1.3_um")
CODE_NAME = re.compile(r"\b[a-z]{2,}[\d.]*_[a-z_]*?(um|deg|hz|kg|mm|s|m)\b")


@pytest.mark.parametrize("space", [BEARING, TABLE, ROTOR], ids=["bearing", "table", "rotor"])
def test_no_help_line_names_a_parameter_by_its_code_name(space):
    """The help line under each input (app/labels.py speaks the Params named in it) has no code
    name left: the rotor's runout_b_scale read "(runout1.3_um; 1 = the same)"."""
    bad = {p.name: help_text(p, space) for p in space if CODE_NAME.search(help_text(p, space))}
    assert not bad, bad


def test_the_rotor_axis_label_is_short_lines_that_fit_the_3d_view():
    """At 1280×720 (normal mode, a 3D view ≈ 490 px wide, label text ≈ 18 px) the side view's
    label was one line of 63 characters, both its ends off the view; now no line is over 40."""
    from types import SimpleNamespace

    from app.scene_rotor import TiltInset

    text = TiltInset.text(SimpleNamespace(scale=267e-6), -4.0, 3.0)
    assert text.startswith("rotor axis, side view ×267\n") and "tilt x -4 µrad, y +3 µrad" in text, text
    assert max(len(line) for line in text.split("\n")) <= 40, text
