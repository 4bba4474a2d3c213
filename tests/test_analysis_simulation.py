"""The linear analysis against the nonlinear sampled simulator (maglev_core.bearing).

Disturbances are switched off and the backup-bearing clearance widened so that the
switch-on transient of C_g / repetitive control stays linear; just inside a computed
limit the transient must die out, just outside it must grow to touchdown.
"""

import numpy as np
import pytest

from maglev_core.analysis.bearing import margins, ranges
from maglev_core.bearing import run_scenario

INSIDE, OUTSIDE = 0.95, 1.05


def quiet(v, **over):
    return {**v, "unbalance_um": 0.0, "runout1_um": 0.0, "runout2_um": 0.0, "runout3_um": 0.0,
            "clearance_um": 1000.0, **over}


def settles(values, duration_s):
    tr, rep = run_scenario(values, duration_s)
    t, i = tr["t_s"], tr["ix_A"]
    early = np.ptp(i[(t > values["enable_at_s"]) & (t < values["enable_at_s"] + 0.2)])
    late = np.ptp(i[t > t[-1] - 0.2])
    return (not rep["touchdown"]) and rep["stable"] and late < 0.05 * early, rep


def diverges(values, duration_s):
    """Touchdown, or the current grows until the amplifier clips (a saturation limit cycle:
    the scenario's own ``stable`` flag can miss it, since the lagging current never quite
    reaches the clip level), or it grows at least tenfold."""
    tr, rep = run_scenario(values, duration_s)
    t, i = tr["t_s"], tr["ix_A"]
    early = np.ptp(i[(t > values["enable_at_s"]) & (t < values["enable_at_s"] + 0.05)])
    late = np.ptp(i[t > t[-1] - 0.2])
    return rep["touchdown"] or rep["saturated"] or not rep["stable"] or late > 10 * early, rep


def test_simulator_agrees_with_sampled_kg_range(xu2017):
    v = quiet(xu2017, enable_rc=False)
    hi = ranges.kg_range(v, "sampled")[1]
    ok, rep = settles({**v, "kg": INSIDE * hi}, 2.0)
    assert ok, rep
    bad, rep = diverges({**v, "kg": OUTSIDE * hi}, 2.0)
    assert bad, rep


def test_simulator_agrees_with_sampled_delay_kg_range(xu2017):
    v = quiet(xu2017, enable_rc=False, compute_delay_samples=1)
    hi = ranges.kg_range(v, "sampled_delay")[1]
    assert settles({**v, "kg": INSIDE * hi}, 2.0)[0]
    assert diverges({**v, "kg": OUTSIDE * hi}, 2.0)[0]
    # the delay-free limit is beyond what the delayed loop tolerates
    assert diverges({**v, "kg": ranges.kg_range(v, "sampled")[1] * 0.99}, 2.0)[0]


def test_simulator_agrees_with_sampled_krc_range(xu2017):
    v = quiet(xu2017)
    hi = ranges.krc_range(v, "sampled")[1]
    ok, rep = settles({**v, "krc": INSIDE * hi}, 3.0)
    assert ok, rep
    bad, rep = diverges({**v, "krc": OUTSIDE * hi}, 3.0)
    assert bad, rep


@pytest.mark.parametrize("which", ["gain_db", "gain_lower_db"])
def test_gain_margins_match_simulated_loop_gain_limits(xu2017, which):
    """Scaling the amplifier gain k_w scales the whole loop gain at u (the break point)."""
    v = quiet(xu2017)
    g = 10 ** (margins.margins(v)[which] / 20)
    kw = v["amp_gain_A_per_V"]
    up = which == "gain_db"
    assert settles({**v, "amp_gain_A_per_V": kw * g * (0.93 if up else 1.07)}, 2.0)[0]
    assert diverges({**v, "amp_gain_A_per_V": kw * g * (1.07 if up else 0.93)}, 2.0)[0]
