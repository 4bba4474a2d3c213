"""Every shipped preset loads, validates and runs; derived presets inherit from their base."""

import numpy as np
import pytest

from maglev_core.presets import load_preset, preset_names
from maglev_core.systems import get_system


@pytest.mark.parametrize("name", preset_names())
def test_shipped_preset_runs(name):
    preset = load_preset(name)
    assert preset.description
    sim = get_system(preset.system).Simulator(preset.values)
    traces = sim.advance(int(0.02 / sim.dt_s))
    assert all(np.all(np.isfinite(v)) for v in traces.values())


def test_derived_preset_overrides_only_what_it_names():
    base, derived = load_preset("xu2017").values, load_preset("xu2017-pid-only").values
    changed = {k for k in base if base[k] != derived[k]}
    assert changed == {"enable_cg", "enable_rc"}
