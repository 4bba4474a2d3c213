"""The dashboard's *report* button (issue 27): the standards report of the values shown is made in
the analysis child (the slow lane's process), with its stages shown in the asking tab, and sent
to that tab as an HTML download; the sim thread keeps stepping meanwhile; one at a time."""

from __future__ import annotations

import json
import re
import time

import pytest

viser = pytest.importorskip("viser")

from polling import CEILING_S  # noqa: E402

from app.dashboard import Dashboard  # noqa: E402
from maglev_core import report  # noqa: E402


class Note:
    def __init__(self, title, body, **kw):
        self.title, self.body, self.bodies = title, body, [body]
        self.loading = kw.get("loading")

    def __setattr__(self, name, value):
        if name == "body" and "bodies" in self.__dict__:
            self.bodies.append(value)
        object.__setattr__(self, name, value)


class FakeClient:
    client_id = 7

    def __init__(self):
        self.files, self.notes = [], []

    def send_file_download(self, name, content, save_immediately=True):
        self.files.append((name, content))

    def add_notification(self, title, body, **kw):
        note = Note(title, body, **kw)
        self.notes.append(note)
        return note


@pytest.fixture()
def dash():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    d = Dashboard(server, preset="xu2017", start=False)
    d.analysis.start()
    yield d
    d.stop()
    server.stop()


def test_report_button_makes_the_report_in_the_analysis_child(dash):
    dash.sim.tick(0.05)
    dash.requests.set_param("bearing", "kg", 600.0)
    dash.sim.tick(0.05)
    client = FakeClient()
    dash.sim.command("report", client)
    t0 = dash.runs["bearing"].sim.t_s
    end = time.monotonic() + CEILING_S
    ticks = 0
    while not client.files and time.monotonic() < end:     # the sim thread goes on meanwhile
        dash.sim.tick(0.02)
        ticks += 1
        time.sleep(0.02)
    assert client.files, "no report arrived"
    assert dash.runs["bearing"].sim.t_s == pytest.approx(t0 + 0.02 * ticks, abs=1e-3)
    name, html = client.files[0]
    assert name == "xu2017_standards_report.html" and html.startswith(b"<!doctype html>")
    text = html.decode("utf-8")
    assert "kg = 600" in text and len(re.findall("data:image/png;base64,", text)) == 3
    # the numbers are the core's for the same values (maglev report's JSON)
    rep = report.report_dict("xu2017", "bearing", dash.runs["bearing"].values, {"kg": 600.0})
    m = rep["axes"][0]
    assert f"{m['sensitivity_peak_db']:.2f} dB" in text and f">{m['iso_zone']}<" in text
    assert f"{rep['ranges']['kg']['sampled'][1]:.4g}" in text
    # progress: the child's stages reached the tab's note, then "sent"
    note = client.notes[0]
    assert any("RC speed sweep" in b for b in note.bodies) and any("figures" in b for b in note.bodies)
    assert note.title == "standards report sent to the browser" and note.loading is False
    assert dash.reporter.stages[0].startswith("margins")
    assert dash.analysis.lanes[1].jobs_done >= 1


def test_one_report_at_a_time_and_rate_limited(dash):
    from app.report_job import ReportExporter

    rx = ReportExporter(dash.server, dash.analysis, min_interval_s=3600.0)
    client, other = FakeClient(), FakeClient()
    other.client_id = 8
    values = dash.runs["bearing"].values
    assert rx.request(client, "bearing", values, "xu2017", {}) is None
    assert "being made" in rx.request(other, "bearing", values, "xu2017", {})      # one at a time
    assert rx.wait_idle(CEILING_S)
    assert "from this browser" in rx.request(client, "bearing", values, "xu2017", {})
    assert len(client.files) == 1 and rx.refused == 2
    rx.stop()


def test_a_failed_report_says_why(dash):
    html, why = dash.analysis.report("nosuchsystem", {}, "x", {})
    assert html is None and "no standards report" in why
    json.dumps(why)
