"""Sliders (issue 21): every float parameter on a track mapped by its Param's scale, the track and
the typed box in sync, a dragged slider's burst of values coalesced by the sim thread, the stable
range of the gains and the speed marked on the tracks (as the verdict finds it), the hotkeys."""

from __future__ import annotations

import math

import pytest

viser = pytest.importorskip("viser")

from polling import CEILING_S, wait_until  # noqa: E402

from app import tracks  # noqa: E402
from app.number_input import shown  # noqa: E402
from app.request_queue import Kind  # noqa: E402
from app.server import shutdown, start  # noqa: E402
from maglev_core.bearing.params import SPACE as BEARING  # noqa: E402
from maglev_core.params import TRACK_STEPS  # noqa: E402
from maglev_core.presets import load_preset  # noqa: E402
from maglev_core.rotor.params import SPACE as ROTOR  # noqa: E402
from maglev_core.table.params import SPACE as TABLE  # noqa: E402
from servers import unstarted_dashboard  # noqa: E402

SPACES = {"xu2017": BEARING, "hu2009": TABLE, "xu2017-rotor": ROTOR}
GAINS = {"xu2017": ("kp", "ki", "kd", "kg", "krc"),
         "hu2009": tuple(f"k{t}_{a}" for a in ("z", "roll", "pitch") for t in "pid")}


# -- the track: one scale per Param --------------------------------------------------------------

@pytest.mark.parametrize("preset", sorted(SPACES))
def test_every_track_position_reads_back_and_stays_in_range(preset):
    """Every whole position's value is in the range, rises with the position, and puts the thumb
    back on that position (so a release leaves the value shown and an arrow never sticks)."""
    for p in SPACES[preset]:
        if not p.on_track:
            continue
        values = [p.at_position(k) for k in range(TRACK_STEPS + 1)]
        assert values[0] == p.low and values[-1] == p.high, p.name
        assert all(a < b for a, b in zip(values, values[1:])), p.name
        assert all(p.nearest_position(v) == k for k, v in enumerate(values)), p.name
        assert all(p.coerce(shown(v)) == v for v in values[::50]), p.name   # the box reads it exactly


@pytest.mark.parametrize("preset", sorted(GAINS))
def test_paper_gains_sit_mid_track_with_fine_steps_either_side(preset):
    """The gains spanning decades are on a log track: the paper's value sits between a quarter
    and four fifths of the track, and an arrow step there changes it by less than 1 %."""
    values = load_preset(preset).values
    for name in GAINS[preset]:
        p = SPACES[preset][name]
        assert p.logarithmic, name
        pos = p.nearest_position(values[name])
        assert 0.25 * TRACK_STEPS <= pos <= 0.8 * TRACK_STEPS, (name, pos)
        step = p.at_position(pos + 1) - p.at_position(pos)
        assert 0 < step < 0.01 * values[name], (name, step)
    assert BEARING["omega_L_rad_s"].logarithmic and not BEARING["speed_hz"].logarithmic   # derived from the range


def test_band_text_and_marks_say_where_no_boundary_is():
    kg = BEARING["kg"]
    assert tracks.band_text(kg, [[0.0, 914.11]]) == "stable for k_g 0 … 914 V/(A·s)"
    assert "no boundary in its range" in tracks.band_text(kg, [[kg.low, kg.high]])
    assert "no boundary up to the slider's end, 5000" in tracks.band_text(kg, [[100.0, kg.high]])
    assert tracks.band_text(kg, []).startswith("unstable for every k_g")
    marks = tracks.track_marks(kg, [[0.0, 914.11]])
    edges = [m for m in marks if (m[0] if isinstance(m, tuple) else m) not in (0, TRACK_STEPS)]
    assert len(edges) == 1 and edges[0][1] == "914"          # the boundary, not the track's end
    assert edges[0][0] == pytest.approx(kg.track_position(914.11))


# -- the controls: a slider under every float's box, in sync --------------------------------------

def test_every_float_parameter_has_a_slider_under_its_box():
    with unstarted_dashboard() as d:
        c = d.views["bearing"].controls
        floats = {p.name for p in BEARING if p.on_track and p.name in c.handles}
        assert floats and set(c.tracks) == floats
        for name, t in c.tracks.items():
            assert t.slider.label == tracks.TRACK_LABEL and (t.slider.min, t.slider.max) == (0, TRACK_STEPS)
            assert t.slider.value == BEARING[name].nearest_position(d.runs["bearing"].values[name])
            assert t.slider.order > c.handles[name].order


def test_a_tour_setting_or_a_typed_value_moves_the_thumb_and_queues_once():
    with unstarted_dashboard() as d:
        c, sim = d.views["bearing"].controls, d.sim
        n = sim.param_changes
        c.handles["kd"].value = shown(0.00062 * 1.5)       # as a tour step or a typed value does
        sim.tick(0.01)
        assert d.runs["bearing"].sim.values["kd"] == 0.00093 and sim.param_changes == n + 1
        assert c.tracks["kd"].slider.value == BEARING["kd"].nearest_position(0.00093)


# -- the sim thread takes the newest value per parameter per tick ---------------------------------

def test_a_burst_of_slider_values_is_applied_once_with_the_newest_value():
    """100 values of k_p and one of k_I queued within one tick: two changes, the newest k_p.
    (Before: all 101 were applied one after another, each in its own atomic block.)"""
    with unstarted_dashboard() as d:
        sim = d.sim
        sim.tick(0.01)
        n = sim.param_changes
        for k in range(100):
            sim.set_param("bearing", "kp", 0.30 + 0.002 * k)
        sim.set_param("bearing", "ki", 9.0)
        sim.tick(0.01)
        assert sim.param_changes == n + 2
        assert sim.coalesced == 99
        assert d.runs["bearing"].sim.values["kp"] == pytest.approx(0.30 + 0.002 * 99)
        # a request of another kind between two values keeps both in order
        sim.set_param("bearing", "kp", 0.41)
        sim.command(Kind.RESET)
        sim.set_param("bearing", "kp", 0.42)
        sim.tick(0.01)
        assert sim.coalesced == 99 and d.runs["bearing"].sim.values["kp"] == 0.42


def test_space_toggles_run_and_pause():
    with unstarted_dashboard() as d:
        assert d.sim.running
        d.sim.command(Kind.RUN_PAUSE)
        d.sim.tick(0.01)
        assert not d.sim.running
        d.sim.command("run_pause")
        d.sim.tick(0.01)
        assert d.sim.running


# -- a client's slider messages -------------------------------------------------------------------

@pytest.fixture(scope="module")
def live():
    server, dash = start(host="127.0.0.1", port=0)
    assert wait_until(lambda: dash.sim.frames > 3)
    yield server, dash
    shutdown(server, dash)


@pytest.fixture()
def client(live):
    from test_app_hostile import Client

    server, dash = live
    c = Client(server)
    c.drain(0.5)
    yield server, dash, c
    c.close()


def _uuid(h) -> str:
    return h._impl.uuid


def test_a_dragged_position_sets_exactly_the_value_the_box_shows(client):
    server, dash, c = client
    t = dash.views["bearing"].controls.tracks["kp"]
    box = dash.views["bearing"].controls.handles["kp"]
    for pos in (600, 650, 700):
        c.send_value(_uuid(t.slider), pos)
    want = BEARING["kp"].at_position(700)
    assert wait_until(lambda: dash.runs["bearing"].sim.values["kp"] == want)
    assert box.value == shown(want) and t.slider.value == 700
    c.send_value(_uuid(box), "0.4")        # back to the paper's, typed (after the typing pause)
    assert wait_until(lambda: dash.runs["bearing"].sim.values["kp"] == 0.4)
    assert t.slider.value == BEARING["kp"].nearest_position(0.4)


@pytest.mark.parametrize("value", [TRACK_STEPS + 1, -1, 700.5, math.nan, "700", True])
def test_a_bad_position_is_refused_and_moves_nothing(client, value):
    server, dash, c = client
    t = dash.views["bearing"].controls.tracks["kg"]
    box = dash.views["bearing"].controls.handles["kg"]
    pos, text, kg = t.slider.value, box.value, dash.runs["bearing"].values["kg"]
    n = len(dash.guard.refusals)
    c.send_value(_uuid(t.slider), value)
    assert wait_until(lambda: len(dash.guard.refusals) > n, CEILING_S)
    assert (t.slider.value, box.value, dash.runs["bearing"].values["kg"]) == (pos, text, kg)


def test_a_refused_typed_value_moves_neither_box_nor_thumb(client):
    server, dash, c = client
    t = dash.views["bearing"].controls.tracks["kd"]
    box = dash.views["bearing"].controls.handles["kd"]
    pos, text = t.slider.value, box.value
    n = len(dash.guard.refusals)
    c.send_value(_uuid(box), "6,2e-4")
    assert wait_until(lambda: len(dash.guard.refusals) > n, CEILING_S)
    assert "decimal point" in dash.guard.refusals[-1][2]
    assert (t.slider.value, box.value) == (pos, text)


# -- the stable range on the track: the verdict's boundaries --------------------------------------

def _level(v: dict, name: str, x: float) -> str:
    from maglev_core.analysis.bearing.verdict import linear_verdict

    return linear_verdict({**v, name: x}, pole=False)["level"]


@pytest.mark.parametrize("name", ["kg", "kp", "speed_hz"])
def test_the_marked_range_is_where_the_verdict_changes(name):
    """k_g's marked range is the verdict's k_g range (the stability panel's); for k_p and the
    speed the verdict is not "unstable" just inside each marked edge and is just outside it
    (one track position), with the RC on as in the paper's Fig. 7 setting."""
    from maglev_core.analysis.bearing.verdict import kg_range, track_range

    v = dict(load_preset("xu2017").values)
    p = BEARING[name]
    bands = track_range(v, name)["bands"]
    if name == "kg":
        assert bands == [kg_range(v)["range"]]
    assert any(lo <= v[name] <= hi for lo, hi in bands)
    edges = [(e, side) for lo, hi in bands for e, side in ((lo, -1), (hi, +1)) if p.low < e < p.high]
    assert edges, bands                        # the paper's setting has a boundary on each of these
    for e, side in edges:
        pos = p.track_position(e)
        assert _level(v, name, e) != "unstable", (name, e)
        assert _level(v, name, p.track_value(pos + side)) == "unstable", (name, e)


def test_the_marked_kg_range_follows_another_gain(live):
    """In the page: k_g's marks and line are the verdict's range for the values as they are, and
    they move when k_p changes (computed in the analysis child, the sim thread never waits)."""
    from maglev_core.analysis.bearing.verdict import kg_range

    server, dash = live
    view = dash.views["bearing"]
    t = view.controls.tracks["kg"]
    line = view.track_bands.items["kg"][2]

    def marked_edges() -> list[float]:
        return sorted(m.value for m in t.slider._marks if m.value not in (0, TRACK_STEPS))

    def shows(values: dict) -> bool:
        rng = kg_range(values)["range"]
        want = tracks.band_text(BEARING["kg"], [rng])
        return (want in line.content and "updating" not in line.content
                and marked_edges() == pytest.approx([BEARING["kg"].track_position(x) for x in rng
                                                     if BEARING["kg"].low < x < BEARING["kg"].high]))

    values = dict(dash.runs["bearing"].values)
    assert wait_until(lambda: shows(values))
    before = marked_edges()
    view.controls.handles["kp"].value = "0.5"
    assert wait_until(lambda: dash.runs["bearing"].values["kp"] == 0.5)
    moved = dict(dash.runs["bearing"].values)
    assert wait_until(lambda: shows(moved))
    assert marked_edges() != before
    view.controls.handles["kp"].value = "0.4"


def test_the_rotor_speed_range_is_the_campbell_grid_between_its_unstable_stretches():
    from app.stability import track_kind
    from app.stability_panel import stable_between

    assert track_kind("rotor", "speed_hz") == "campbell" and track_kind("rotor", "kp") is None
    assert stable_between([[52.0, 65.0]], 10.0, 400.0) == [[10.0, 52.0], [65.0, 400.0]]
    assert stable_between([], 10.0, 400.0) == [[10.0, 400.0]]
    assert stable_between([[0.0, 13.0], [390.0, 400.0]], 10.0, 400.0) == [[13.0, 390.0]]
    assert stable_between([[0.0, 400.0]], 10.0, 400.0) == []
