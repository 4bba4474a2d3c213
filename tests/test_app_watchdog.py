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


def test_a_child_waiting_for_a_core_is_not_taken_for_a_hung_one():
    """The hang check counts the child's CPU time, not wall time: on a loaded machine a job's
    child waits for a core (the rotor's Campbell job, 2.6 s of CPU, took 30 s of wall time at
    load 17 and was killed as hung over and over). Here one child sleeps (no CPU, like a child
    that waits) and one spins: past the limit the spinning one is hung, the sleeping one not."""
    import subprocess
    import sys

    from app.analysis_worker import _cpu_s, hung

    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"])
    spinner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        t0, cpu_sleep0, cpu_spin0 = time.monotonic(), _cpu_s(sleeper.pid), _cpu_s(spinner.pid)
        assert cpu_sleep0 is not None and cpu_spin0 is not None
        assert wait_until(lambda: hung(spinner.pid, t0, cpu_spin0, 0.5))
        assert time.monotonic() - t0 > 0.5       # the limit has passed in wall time too ...
        assert not hung(sleeper.pid, t0, cpu_sleep0, 0.5)   # ... and the waiting child is not hung
    finally:
        for p in (sleeper, spinner):
            p.kill()
            p.wait()
