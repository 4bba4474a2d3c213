"""The timeline's recorder (issue 27, app/timeline.py): the memory bound holds for any setting,
the envelope keeps every extreme, the full-rate part is the trace buffer's samples, and the
marks sit at the samples where things happened."""

from __future__ import annotations

import numpy as np
import pytest

from app.buffer import TraceBuffer
from app.timeline import MAX_BYTES, Timeline, TimelineError, plan
from maglev_core.presets import load_preset
from maglev_core.systems import get_system


def _chunks(n_total, chunk, dt, channels=3, seed=1):
    rng = np.random.default_rng(seed)
    for k0 in range(0, n_total, chunk):
        k = np.arange(k0, min(n_total, k0 + chunk))
        tr = {"t_s": k * dt}
        for c in range(channels):
            tr[f"c{c}"] = rng.normal(size=k.size)
        tr["contact"] = ((k >= 30_000) & (k < 30_500)).astype(float)
        yield tr


@pytest.mark.parametrize("channels, dt", [(10, 5e-5), (18, 5e-5), (16, 1e-4), (18, 2e-5), (18, 1e-3)])
@pytest.mark.parametrize("span_s", [1.0, 60.0, 600.0])
def test_the_memory_bound_holds_for_any_setting(channels, dt, span_s):
    p = plan(channels, dt, span_s)
    assert p.nbytes <= MAX_BYTES
    assert p.bins * p.decimation * dt >= span_s            # the whole span is held
    assert p.decimation * dt >= 1e-3 * (1 - 1e-9)


def test_a_setting_that_cannot_fit_is_refused():
    with pytest.raises(TimelineError):
        plan(200, 5e-5)                  # 5 s of 200 channels at full rate alone: 160 MB
    with pytest.raises(TimelineError):
        plan(18, 5e-5, span_s=100_000.0)
    with pytest.raises(TimelineError):
        plan(3, float("nan"))


def test_envelope_keeps_every_extreme_and_the_bound_is_what_is_allocated():
    dt = 5e-5
    buf = TraceBuffer(int(5.0 / dt))
    tl = Timeline(buf, dt, span_s=20.0)
    everything = []
    for tr in _chunks(int(25.0 / dt), 997, dt):          # chunks that do not line up with the bins
        buf.append(tr)
        tl.record(tr)
        everything.append(tr)
    assert tl.nbytes <= MAX_BYTES and tl.nbytes == pytest.approx(
        tl.plan.full_rate_bytes + tl.plan.envelope_bytes, rel=0.01)
    allc = {k: np.concatenate([c[k] for c in everything]) for k in everything[0]}
    # a window 10 … 12 s (beyond the full-rate 5 s): the envelope's bins, min and max exact
    w, exact = tl.window(12.0, 2.0)
    assert not exact
    d = tl.plan.decimation
    k0 = int(round(10.0 / dt))
    for j in (0, 7, 100):
        seg = allc["c1"][k0 + j * d:k0 + (j + 1) * d]
        assert w["c1"][2 * j] == seg.min() and w["c1"][2 * j + 1] == seg.max()
    # the full-rate part: every sample, as recorded
    w, exact = tl.window(24.9, 0.5)
    assert exact and np.array_equal(w["c0"], allc["c0"][(allc["t_s"] > 24.4 + 1e-9) & (allc["t_s"] <= 24.9 + 1e-9)])
    lo, hi = tl.span()
    assert hi == pytest.approx(25.0 - dt) and lo == pytest.approx(25.0 - 20.0, abs=2 * d * dt)


def test_touchdown_and_liftoff_marks_are_at_the_contact_edges():
    dt = 5e-5
    buf = TraceBuffer(int(5.0 / dt))
    tl = Timeline(buf, dt, span_s=60.0)
    for tr in _chunks(40_000, 1234, dt):
        buf.append(tr)
        tl.record(tr)
    td, lo = tl.last_mark("touchdown"), tl.last_mark("liftoff")
    assert td.t_s == pytest.approx(30_000 * dt) and lo.t_s == pytest.approx(30_500 * dt)
    tl.mark("action", "push")
    assert tl.last_mark("action").t_s == pytest.approx(39_999 * dt)


def test_a_real_touchdown_is_marked_where_the_simulator_recorded_it():
    """The bearing with k_rc far beyond its stable range touches down: the mark is the first
    sample with contact, and the timeline's value there is the simulator's."""
    p = load_preset("xu2017")
    system = get_system(p.system)
    sim = system.Simulator({**p.values, "krc": 3.0})
    buf = TraceBuffer(int(5.0 / sim.dt_s))
    tl = Timeline(buf, sim.dt_s)
    rec = []
    for _ in range(40):
        tr = sim.advance(1000)
        buf.append(tr)
        tl.record(tr, sim.status())
        rec.append(tr)
    allc = {k: np.concatenate([c[k] for c in rec]) for k in rec[0]}
    hit = np.flatnonzero(allc["contact"] > 0)
    assert hit.size, "no touchdown in 2 s"
    td = tl.marks_between(0.0, 10.0)
    first = next(m for m in td if m.kind == "touchdown")
    assert first.t_s == allc["t_s"][hit[0]]
    v = tl.at(first.t_s)
    assert v["exact"] and v["ix_A"] == allc["ix_A"][hit[0]]
    assert any(m.kind == "switch_on" for m in td)          # C_g / RC at enable_at_s
