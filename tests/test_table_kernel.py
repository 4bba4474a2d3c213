"""Hu 2009 table kernel: compiled step == its plain-Python .py_func; bounded for any gains."""

import numpy as np
import pytest

from maglev_core.presets import load_preset
from maglev_core.table import kernel as K
from maglev_core.table.fuzzy_pid import RULES
from maglev_core.table.simulator import Simulator, coefficients


@pytest.fixture(scope="module")
def base():
    return load_preset("hu2009").values


@pytest.mark.parametrize("over", [
    {},
    {"controller": "pid", "decoupling": False, "pair1_strength_pct": -20.0},
    {"pid_form": "pid", "com_x_mm": 5.0, "payload_kg": 0.5},
])
def test_compiled_equals_python_reference(base, over):
    sim = Simulator({**base, **over, "warmup_s": 0.0})
    sim.trigger("step")
    sim.trigger("push")
    sim.advance(0)                                   # apply the actions
    s0 = sim._st.copy()
    n = 300
    out_c, out_p = np.zeros((n, K.N_OUT)), np.zeros((n, K.N_OUT))
    s_c, s_p = s0.copy(), s0.copy()
    K.run(n, sim._co, s_c, RULES, out_c)
    K.run.py_func(n, sim._co, s_p, RULES, out_p)
    assert np.allclose(out_c, out_p, rtol=1e-9, atol=1e-12)
    assert np.allclose(s_c, s_p, rtol=1e-9, atol=1e-15)
    assert np.ptp(out_c[:, K.OUT_Z]) > 1.0          # the table moved (µm): the comparison is not trivial


def test_zoh_of_the_amplifier_lag(base):
    c = coefficients(base)
    h = c[K.C_DT] / c[K.C_NSUB]
    tau = 1 / (2 * np.pi * base["amp_bandwidth_hz"])
    assert c[K.C_AMP_A] == pytest.approx(np.exp(-h / tau), rel=1e-12)
    assert c[K.C_AMP_A] + c[K.C_AMP_B] == pytest.approx(1.0, rel=1e-12)


@pytest.mark.parametrize("over, expect", [
    # absurdly high gains: whether the table also touches its stops depends on where in the
    # limit cycle the clipped amplifier leaves it (numpy 2.4 / numba 0.68: it does not), so the
    # test asks for the bound it means, the amplifier at its current limit
    ({"kp_z": 20.0, "kd_z": 0.1, "ki_z": 200.0}, "saturated"),
    ({"kp_z": 0.0, "ki_z": 0.0, "kd_z": 0.0}, "touchdown"),          # no control: falls onto the stops
    ({"fuzzy_output_scale": 1.0, "payload_kg": 20.0}, "touchdown"),  # Table 1 literally, 20 kg: 4× the liftable load
    ({"kd_z": 0.0, "kp_z": 0.1, "decoupling": False, "sample_rate_hz": 500.0}, "touchdown"),  # k_p below its stable range (0.19)
])
def test_bounded_and_finite_for_any_gains(base, over, expect):
    sim = Simulator({**base, **over, "warmup_s": 0.0})
    sim.trigger("step")
    tr = sim.advance(3000)
    for k, x in tr.items():
        assert np.all(np.isfinite(x)), k
    gap_limit = base["gap_mm"] * 2
    for k in range(1, 5):
        assert np.all(np.abs(tr[f"gap{k}_mm"]) < gap_limit)
        assert np.all(np.abs(tr[f"i{k}_A"]) <= base["current_limit_A"] + 1e-12)
    assert sim.status()[expect]


def test_no_touchdown_and_level_at_the_paper_values(base):
    sim = Simulator(base)
    tr = sim.advance(2000)
    assert not sim.status()["touchdown"]
    assert np.max(np.abs(tr["roll_mrad"])) < 1e-9 and np.max(np.abs(tr["pitch_mrad"])) < 1e-9
    assert np.ptp(tr["z_um"]) < 0.01                  # seeded at equilibrium: stays put
