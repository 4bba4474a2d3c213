"""The analysis children are supervised (issue 10): a child killed (SIGKILL) or stopped
(SIGSTOP) is replaced by the watchdog, the page says "analysis restarting" meanwhile, and the
badge of the current values comes back without any parameter change."""

from __future__ import annotations

import os
import signal
import time

import pytest

viser = pytest.importorskip("viser")

from polling import CEILING_S, wait_until  # noqa: E402

from app.dashboard import Dashboard  # noqa: E402





@pytest.fixture(scope="module")
def dash():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    d = Dashboard(server, preset="xu2017", start=True)    # sim thread publishing, lanes running
    assert d.analysis.ready.wait(CEILING_S), "analysis process did not start"
    yield d
    d.stop()
    server.stop()


def badge(d) -> str:
    return d.views["bearing"].stability.badge.content


def healthy(d) -> bool:
    return "ISO zone" in badge(d) and d.analysis.restarting is None and "restarting" not in badge(d)


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGSTOP])
def test_watchdog_replaces_a_dead_or_stopped_child_and_restores_the_badge(dash, sig):
    assert wait_until(lambda: healthy(dash)), badge(dash)
    lane = dash.analysis.lanes[0]           # the fast lane: badge and locus
    old = lane._proc
    restarts0 = dash.analysis.restarts
    t0 = time.monotonic()
    os.kill(old.pid, sig)
    try:
        assert wait_until(lambda: dash.analysis.restarts > restarts0)
        detected_s = time.monotonic() - t0
        # the page says so while the new child imports the analysis
        assert wait_until(lambda: "analysis restarting" in badge(dash) or healthy(dash))
        assert wait_until(lambda: healthy(dash)), badge(dash)
        print(f"{signal.Signals(sig).name}: restart began after {detected_s:.2f} s, "
              f"badge back after {time.monotonic() - t0:.1f} s")
        assert lane._proc is not old and lane._proc.poll() is None
        assert old.poll() is not None        # the stopped one was killed, not left behind
    finally:
        if old.poll() is None:
            old.kill()


def test_a_child_dying_mid_job_reruns_the_job(dash):
    assert wait_until(lambda: healthy(dash))
    h = dash.views["bearing"].controls.handles["kg"]
    h.value = "640"                          # a new badge job starts
    lane = dash.analysis.lanes[0]
    os.kill(lane._proc.pid, signal.SIGKILL)
    assert wait_until(lambda: healthy(dash) and "k_g = 640" in dash.views["bearing"].stability.locus_caption.content)
    r = dash.analysis.snapshot("bearing")[0]["badge"]
    assert r.error is None and dict(r.values_key[1:])["kg"] == 640.0
