"""The per-block coefficient memo of ``Layout.coefficients`` (issue 13: a sweep builds each
block's coefficients once per distinct value set, not per point). A remembered vector must be
the very floats a fresh computation gives, whichever parameter changed — also parameters a
block reads without declaring them (the table's clock reads the mass through its substep
count)."""

from __future__ import annotations

import pytest

from maglev_core.bearing import chain as bearing_chain
from maglev_core.layout import _key
from maglev_core.presets import load_preset
from maglev_core.table import chain as table_chain

CASES = [
    (bearing_chain, "xu2017", ({}, {"kg": 410.0}, {"krc": 0.0}, {"speed_hz": 123.4}, {"mass_kg": 3.1},
                               {"unbalance_phase_deg": -0.0}, {"enable_rc": False}, {"sample_rate_hz": 10000.0})),
    (table_chain, "hu2009", ({}, {"payload_kg": 1.7}, {"com_x_mm": 4.0}, {"controller": "pid"},
                             {"kp_z": 2.5}, {"sample_rate_hz": 5000.0})),
]


def _fresh(layout, v, dt):
    for _, _, _, memo in layout._fill:
        memo.clear()
    return layout.coefficients(v, dt)


@pytest.mark.parametrize("chain,preset,changes", CASES, ids=["bearing", "table"])
def test_memo_gives_the_fresh_floats_whatever_changes(chain, preset, changes):
    values = dict(load_preset(preset).values)
    layout = chain.LAYOUT
    points = [{**values, **c} for c in changes]
    fresh = [_fresh(layout, v, 1.0 / v["sample_rate_hz"]).tobytes() for v in points]
    for order in (points, points[::-1], points + points):  # hits and misses in every order
        for v in order:
            got = layout.coefficients(v, 1.0 / v["sample_rate_hz"]).tobytes()
            assert got == fresh[points.index(v)], {k: v[k] for k in v if v[k] != values[k]}
    assert chain.coefficients(points[-1]).tobytes() == fresh[-1]


def test_memo_keys_tell_apart_what_equality_does_not():
    assert len({_key(0.0), _key(-0.0), _key(0), _key(False)}) == 4
    assert len({_key(1), _key(1.0), _key(True)}) == 3
