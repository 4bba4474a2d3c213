"""Issue 27's timeline in a real browser: force a touchdown, pause one tab, jump to the last
touchdown, and read from the page the sim time of the touchdown and the coil current at that
instant — equal (to the buffer's resolution: one sample, printed to 6 digits) to what the
simulator produced, recorded independently here; replay at 0.1× advances the tab's time at
0.1× of the wall clock; a second tab stays live meanwhile; "live again" returns."""

from __future__ import annotations

import re
import time

import numpy as np
import pytest
from browsers import CEILING_MS, CEILING_S, open_page, wait_until   # skips the module without Chromium

SHOWN = re.compile(r"this tab shows t = ([0-9.]+) s \(full rate\)")
CURRENT = re.compile(r"at this moment: t = ([0-9.]+) s · ix_A = (\S+) ·")
STATUS_T = re.compile(r"· t = ([0-9.]+) s ·")


def _text(pg, pattern) -> re.Match:
    loc = pg.get_by_text(pattern).first
    loc.wait_for(timeout=CEILING_MS)
    m = pattern.search(loc.text_content())
    assert m, loc.text_content()
    return m


def _now(pg, pattern) -> re.Match | None:
    """The pattern in the page's text as it is now (no waiting), or None."""
    loc = pg.get_by_text(pattern)
    return pattern.search(loc.first.text_content() or "") if loc.count() else None


def _tab_t(pg) -> float:
    return float(_text(pg, re.compile(r"this tab shows t = ([0-9.]+) s")).group(1))


def test_touchdown_pause_jump_replay_while_another_tab_stays_live(live, browser):
    server, dash = live
    run = dash.runs["bearing"]
    rec: dict[str, list] = {"t_s": [], "ix_A": [], "contact": []}
    real_append = run.buffer.append

    def recording(traces):            # every sample the simulator produced, kept apart from the app
        for k in rec:
            rec[k].append(np.asarray(traces[k]).copy())
        real_append(traces)

    run.buffer.append = recording
    a = open_page(browser, server)
    b = open_page(browser, server)
    try:
        dash.sim.set_param("bearing", "krc", 3.0)          # far beyond its stable range: touches down
        assert wait_until(lambda: run.timeline.last_mark("touchdown") is not None, CEILING_S), (
            run.sim.t_s, run.sim.values.get("krc"), run.sim.status(), dash.sim.running, dash.sim.error)
        a.get_by_text("timeline (this tab)").first.click()
        a.get_by_role("button", name="pause here (look back)").click()
        paused_at = _tab_t(a)
        a.get_by_role("button", name="jump to the last touchdown").click()

        def jumped():   # the tab's two lines follow the jump over a frame or two: both moved to it
            shown, now = _now(a, SHOWN), _now(a, CURRENT)
            return (shown is not None and now is not None and float(shown.group(1)) != paused_at
                    and abs(float(shown.group(1)) - float(now.group(1))) <= 1e-9)
        assert wait_until(jumped), (paused_at, _now(a, SHOWN), _now(a, CURRENT))
        shown = float(_text(a, SHOWN).group(1))
        m = _text(a, CURRENT)
        t_read, i_read = float(m.group(1)), m.group(2)
        assert t_read == pytest.approx(shown, abs=1e-9)
        t = np.concatenate(rec["t_s"])
        dt = run.sim.dt_s
        j = int(np.argmin(np.abs(t - t_read)))
        assert abs(t[j] - t_read) <= 0.5 * dt                         # the sample shown
        contact = np.concatenate(rec["contact"]) > 0
        assert contact[j] and not contact[j - 1]                      # a touchdown: its first contact sample
        assert i_read == f"{np.concatenate(rec['ix_A'])[j]:.6g}"       # the current the simulator produced there
        # the 3D mark of the moment is in the paused tab's own scene only
        assert wait_until(lambda: sum(t._ghost is not None for t in dash.timelines.tabs.values()) == 1)
        # replay at 0.1× (the default speed): the tab's time advances at a tenth of the wall clock
        live_b0 = float(_text(b, STATUS_T).group(1))
        a.get_by_role("button", name="replay from the moment shown").click()
        _text(a, re.compile(r"replay 0\.1×"))
        t1, w1 = _tab_t(a), time.monotonic()
        assert wait_until(lambda: time.monotonic() - w1 > 4.0, CEILING_S)
        t2, w2 = _tab_t(a), time.monotonic()
        rate = (t2 - t1) / (w2 - w1)
        assert 0.05 < rate < 0.15, rate
        # the other tab stayed live: no timeline of its own paused, its run time moved on
        assert b.get_by_text(re.compile(r"^live — pause to look back")).first.is_visible() or \
            "live" in b.get_by_text(re.compile("pause to look back")).first.text_content()
        assert float(_text(b, STATUS_T).group(1)) > live_b0 + 1.0
        a.get_by_role("button", name="live again").click()
        a.get_by_text(re.compile("pause to look back over the last minute")).first.wait_for(timeout=CEILING_MS)
        assert wait_until(lambda: all(t._ghost is None for t in dash.timelines.tabs.values()))
        # another machine: each tab's folder is rebuilt for it and the run goes on (a second value
        # guard on a tab's GUI used to raise in the sim thread here)
        dash.sim.command("system", "table")
        assert wait_until(lambda: dash.sim.active == "table" and dash.runs["table"].sim is not None
                          and dash.runs["table"].sim.t_s > 0.5), dash.sim.error
        assert dash.sim.error is None and all(t.system == "table" for t in dash.timelines.tabs.values())
        dash.sim.command("system", "bearing")
        assert wait_until(lambda: dash.sim.active == "bearing" and all(
            t.system == "bearing" for t in dash.timelines.tabs.values())) and dash.sim.error is None
    finally:
        run.buffer.append = real_append
        dash.sim.set_param("bearing", "krc", 0.8)
        a.close()
        b.close()
