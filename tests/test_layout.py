"""The declared chains and the layout derived from them (maglev_core/layout.py, <machine>/chain.py)."""

from __future__ import annotations

import numpy as np
import pytest

from maglev_core.bearing import chain as bearing_chain
from maglev_core.bearing import kernel as bearing_kernel
from maglev_core.bearing.params import SPACE as BEARING_SPACE
from maglev_core.layout import Block, Layout, ensure_current
from maglev_core.rotor import chain as rotor_chain
from maglev_core.rotor import kernel as rotor_kernel
from maglev_core.rotor.params import SPACE as ROTOR_SPACE
from maglev_core.table import chain as table_chain
from maglev_core.table import kernel as table_kernel
from maglev_core.table.params import SPACE as TABLE_SPACE


@pytest.mark.parametrize("chain", [bearing_chain, table_chain, rotor_chain], ids=["bearing", "table", "rotor"])
def test_slots_tile_the_arrays_without_overlap(chain):
    L = chain.LAYOUT
    for table, size in ((L._coef, L.n_coef), (L._glob, L.n_state)):
        used = np.zeros(size, dtype=int)
        for o, k in table.values():
            used[o:o + k] += 1
        if table is L._glob:
            used[:L.channels * L.stride] += 1          # the per-channel part
        assert np.all(used == 1)


@pytest.mark.parametrize("chain,space", [(bearing_chain, BEARING_SPACE), (table_chain, TABLE_SPACE),
                                         (rotor_chain, ROTOR_SPACE)], ids=["bearing", "table", "rotor"])
def test_every_declared_param_exists(chain, space):
    assert set(chain.LAYOUT.params()) <= set(space.names)


def test_kernel_indices_come_from_the_layout():
    L = bearing_chain.LAYOUT
    assert bearing_kernel.AXIS == L.stride and bearing_kernel.N_STATE == L.n_state
    assert bearing_kernel.GI == L.state("cg", "gi") and bearing_kernel.CG_ON == L.coef("cg", "on")
    assert table_kernel.S_INT == table_chain.LAYOUT.glob("pid", "int") and table_kernel.N_COEF == table_chain.LAYOUT.n_coef
    R = rotor_chain.LAYOUT
    assert R.channels == 4 and rotor_kernel.CH == R.stride and rotor_kernel.N_STATE == R.n_state
    assert rotor_kernel.NS1 == R.state("notch", "s1") and rotor_kernel.W_RC == R.glob("supervisor", "w_rc")


def test_the_rotor_reuses_the_bearing_blocks():
    """Where a rotor block is the bearing's, it is the very same declaration (not a copy)."""
    for name in ("clock", "supervisor", "sensor", "cg", "pid", "rc", "notch", "delay", "amplifier"):
        assert rotor_chain.LAYOUT.block(name) is bearing_chain.LAYOUT.block(name), name
    assert rotor_chain.SWITCHABLE == ("cg", "rc", "notch", "cross")


def test_coefficient_count_is_checked():
    bad = Block("b", coefs=("a", "b[2]"), coefficients=lambda v, dt: (1.0, 2.0))
    with pytest.raises(ValueError, match="2 coefficients for 3 slots"):
        Layout((bad,)).coefficients({}, 1.0)
    with pytest.raises(ValueError, match="duplicate"):
        Layout((bad, bad))


def test_enabled_set(xu2017):
    assert bearing_chain.enabled(xu2017) == {"cg", "rc"}
    assert bearing_chain.enabled(xu2017, off=("rc",)) == {"cg"}
    assert bearing_chain.enabled({**xu2017, "enable_cg": False, "enable_rc": False}, on=("rc",)) == {"rc"}
    with pytest.raises(ValueError, match="unknown switchable"):
        bearing_chain.enabled(xu2017, on=("pid",))


def test_a_stale_compiled_kernel_is_recompiled():
    class Stale:
        key, recompiled = 1, 0

        def __call__(self, *args):
            return self.key

        def recompile(self):
            self.recompiled += 1
            self.key = 7

    d = Stale()
    ensure_current(d, 7)
    assert d.recompiled == 1
    ensure_current(d, 7)
    assert d.recompiled == 1
    co, st = bearing_kernel.new_coefficients(), bearing_kernel.new_state()
    assert bearing_kernel.run(0, co, st, np.zeros((2, 1)), np.zeros((0, len(bearing_kernel.COLUMNS)))) \
        == bearing_kernel.LAYOUT_KEY
