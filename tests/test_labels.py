"""Labels for people: every parameter of both machines has words (and its unit once), no
label shows a raw identifier, and the help is on the page without hovering."""

from __future__ import annotations

import re

import pytest

from maglev_core.bearing.params import SPACE as BEARING
from maglev_core.params import Param, ParamSpace
from maglev_core.rotor.params import SPACE as ROTOR
from maglev_core.table.params import SPACE as TABLE

SNAKE = re.compile(r"\b[a-z]{2,}_[a-z0-9]+")   # enable_cg, omega_L_rad_s; not k_g or x_r1


@pytest.mark.parametrize("space", [BEARING, TABLE], ids=lambda s: s.system)
def test_every_parameter_has_words_and_its_unit_once(space):
    for p in space:
        assert p.words, p.name
        assert not SNAKE.search(p.label), p.label
        if p.unit:
            assert p.label.count(f"[{p.unit}]") == 1 and p.label.endswith(f"[{p.unit}]"), p.label
            assert p.label.count("[") == 1, p.label
        if p.symbol:
            assert p.label.startswith(f"{p.symbol} · "), p.label


def test_label_example_from_the_issue():
    assert BEARING["kg"].label == "k_g · current-integral feedback gain [V/(A·s)]"
    assert BEARING["contact_stiffness_N_per_m"].label == "backup-bearing contact stiffness [N/m]"


def test_fallback_label_spells_out_the_name():
    p = Param("contact_stiffness_N_per_m", "N/m", 0, 1)
    assert p.label == "contact stiffness [N/m]"


def test_labels_for_unknown_names_are_refused():
    space = ParamSpace("x", (Param("a_mm", "mm", 0, 1),))
    with pytest.raises(ValueError, match="unknown"):
        space.labelled({"b_mm": ("b", "bee")})


def test_page_labels_and_help_lines():
    viser = pytest.importorskip("viser")
    from app.panels import ParamControls

    class Sink:
        def set_param(self, *a): ...

    from maglev_core.presets import load_preset

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        values = load_preset("xu2017").values
        controls = ParamControls(server.gui, BEARING, values, Sink())
        for name, h in controls.handles.items():
            assert h.label == BEARING[name].label and not SNAKE.search(h.label)
    finally:
        server.stop()


@pytest.mark.parametrize("space", [BEARING, TABLE, ROTOR], ids=lambda s: s.system)
def test_help_lines_name_no_parameter_and_repeat_no_unit(space):
    """The grey line under an input: no other parameter by its identifier ("on from
    enable_at_s" read as code), no second "Unit V/V." under a label that ends in [V/V], no
    "Range true|false" under a checkbox."""
    from app.labels import help_text

    names = [n for n in space.names if "_" in n]
    for p in space:
        text = help_text(p, space)
        found = [n for n in names if re.search(rf"(?<![\w.]){re.escape(n)}(?!\w)", text)]
        assert not found, (p.name, found, text)
        assert "Unit" not in text and "true|false" not in text, text
    if "enable_cg" in space.names:
        assert "the switch-on time of the low-power parts" in help_text(space["enable_cg"], space)
