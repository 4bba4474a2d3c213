"""CSV export (issue 10): the sim thread only snapshots; formatting and sending happen on the
exporter's thread; one export at a time and one per tab every few seconds."""

from __future__ import annotations

import threading

import pytest

viser = pytest.importorskip("viser")

from polling import CEILING_S  # noqa: E402

import app.export as export  # noqa: E402
from app.dashboard import Dashboard  # noqa: E402



@pytest.fixture()
def dash():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    d = Dashboard(server, preset="xu2017", start=False)
    yield d
    d.stop()
    server.stop()


def test_sim_thread_keeps_stepping_while_an_export_is_formatted(dash, monkeypatch):
    release = threading.Event()
    seen = {}
    real = export.traces_csv

    def slow_csv(traces, **kw):
        seen["thread"] = threading.current_thread().name
        assert release.wait(CEILING_S)
        return real(traces, **kw)

    monkeypatch.setattr(export, "traces_csv", slow_csv)
    for _ in range(4):
        dash.sim.tick(0.05)
    n = len(dash.runs["bearing"].buffer)
    dash.sim.command("export", None)
    t0 = dash.runs["bearing"].sim.t_s
    for _ in range(10):                      # formatting is blocked: the sim thread is not
        dash.sim.tick(0.05)
    assert dash.runs["bearing"].sim.t_s == pytest.approx(t0 + 0.5, abs=1e-3)
    release.set()
    assert dash.exporter.wait_idle(CEILING_S)
    assert seen["thread"].startswith("maglev-export")
    name, content = dash.last_export
    rows = [ln for ln in content.decode().splitlines() if not ln.startswith("#")]   # setup header (issue 11)
    assert len(rows) - 1 == n     # the snapshot taken at the request


def test_exports_are_rate_limited_per_client(dash):
    ex = export.CsvExporter(dash.server, min_interval_s=3600.0)
    traces = dash.runs["bearing"].buffer.latest()

    class FakeClient:
        def __init__(self, cid):
            self.client_id = cid
            self.files = []

        def send_file_download(self, name, content, save_immediately=True):
            self.files.append(name)

        def add_notification(self, *a, **kw):     # the progress note (its own test below)
            return type("Note", (), {})()

    a, b = FakeClient(1), FakeClient(2)
    assert ex.request(a, "a.csv", traces) is None
    assert ex.wait_idle(CEILING_S)
    assert "from this browser" in ex.request(a, "a.csv", traces)   # the same tab again: refused
    assert ex.request(b, "b.csv", traces) is None               # another tab: allowed
    assert ex.wait_idle(CEILING_S)
    assert a.files == ["a.csv"] and b.files == ["b.csv"] and ex.refused == 1
    ex.stop()


def test_an_export_its_client_has_not_taken_blocks_the_next_ones(dash, monkeypatch):
    """In flight until taken (issue 20): a client that never reads holds one export, no more;
    all exports in flight together stay under the bound."""
    ex = export.CsvExporter(dash.server, min_interval_s=0.0, max_in_flight_bytes=1)
    traces = dash.runs["bearing"].buffer.latest()
    reading = {7: True, 8: True}
    monkeypatch.setattr(export.slow_clients, "flowing", lambda server, cid: reading.get(cid))
    monkeypatch.setattr(export, "TAKEN_AFTER_S", 0.0)

    class FakeClient:
        def __init__(self, cid):
            self.client_id = cid

        def send_file_download(self, name, content, save_immediately=True):
            reading[self.client_id] = False             # queued, and this client never reads

        def add_notification(self, *a, **kw):     # the progress note (its own test below)
            return type("Note", (), {})()

    slow, other = FakeClient(7), FakeClient(8)
    assert ex.request(slow, "a.csv", traces) is None
    assert ex.wait_idle(CEILING_S)
    assert ex.in_flight_bytes() == len(ex.last_export[1]) > 0
    assert "still being sent" in ex.request(slow, "a.csv", traces)
    assert "other exports are still being sent" in ex.request(other, "b.csv", traces)
    reading[7] = True                                   # it read them after all
    assert ex.request(other, "b.csv", traces) is None
    assert ex.wait_idle(CEILING_S)
    assert ex.exports == 2 and ex.refused == 2
    ex.stop()


def test_the_asking_tab_sees_how_far_its_csv_is(monkeypatch):
    """Issue 22 point 10: a 10.8 MB export took 5.5 s with nothing shown. The asking tab gets a
    note (loading) whose text says how far the formatting is, then "sent" with the size."""
    import numpy as np

    class Note:
        def __init__(self, **kw):
            self.__dict__.update(kw)
            self.bodies = [kw["body"]]

        def __setattr__(self, k, v):
            if k == "body" and "bodies" in self.__dict__:
                self.bodies.append(v)
            object.__setattr__(self, k, v)

    class Client:
        client_id = 7
        notes: list = []
        files: list = []

        def add_notification(self, title, body, **kw):
            self.notes.append(Note(title=title, body=body, **kw))
            return self.notes[-1]

        def send_file_download(self, name, content, save_immediately=True):
            self.files.append((name, len(content)))

    monkeypatch.setattr(export, "PROGRESS_S", 0.0)
    monkeypatch.setattr(export.viser_private, "remote_host", lambda server, cid: "127.0.0.1")   # no server here
    ex = export.CsvExporter(server=None)
    client = Client()
    traces = {"t_s": np.arange(3000) * 5e-5, "x_um": np.zeros(3000)}
    assert ex.request(client, "bearing_traces.csv", traces) is None
    assert ex.wait_idle(CEILING_S)
    note = client.notes[0]
    assert note.loading is False and note.title == "CSV sent to the browser" and client.files
    assert "3,000 samples × 2 channels" in note.bodies[0] and note.bodies[0].endswith("— 0%")
    assert any(b.endswith("— 100%") for b in note.bodies) and note.body.endswith("MB")
    ex.stop()
