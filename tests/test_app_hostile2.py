"""Hostile input, round two (issue 20), over real websocket connections to a live loopback
server: only the message types the dashboard uses are accepted, a share-URL request is
refused (no tunnel is built: the tunnel class is a stub here, nothing leaves the machine),
file transfers go only to the upload control and are bounded before they are buffered, and
a bad upload gets a clear message in its tab. Plus issue 19's start-up check of viser's
private API, and the small ones: text clipped and shown literally, the IPv6 address printed."""

from __future__ import annotations

import urllib.request

import msgspec
import pytest

viser = pytest.importorskip("viser")

from polling import CEILING_S, wait_until  # noqa: E402
from test_app_hostile import Client  # noqa: E402

from app import message_gate, viser_private  # noqa: E402
from app.request_queue import Kind, RequestQueue  # noqa: E402
from app.server import address, open_server, shutdown, start  # noqa: E402
from app.text import MAX_SHOWN_CHARS, clip, literal  # noqa: E402


class StubTunnel:
    """Stands in for viser's ViserTunnel: records that one was asked for, connects nowhere
    (no socket, no name lookup): its status is "failed" at once."""

    built: list[tuple] = []

    def __init__(self, *args, **kwargs):
        StubTunnel.built.append(args)

    def on_connect(self, fn):
        return fn

    on_disconnect = on_connect

    def get_status(self) -> str:
        return "failed"

    def get_url(self) -> None:
        return None

    def close(self) -> None:
        pass


@pytest.fixture(scope="module")
def live():
    mp = pytest.MonkeyPatch()
    mp.setattr("viser._viser.ViserTunnel", StubTunnel)
    server, dash = start(host="127.0.0.1", port=0)
    assert wait_until(lambda: dash.sim.frames > 3)
    yield server, dash
    shutdown(server, dash)
    mp.undo()


@pytest.fixture()
def tab(live):
    server, dash = live
    dash.sim.command("run")
    c = Client(server, origin=f"http://127.0.0.1:{server.get_port()}")
    c.drain(0.5)
    n = len(server.get_clients())
    assert wait_until(lambda: len(server.get_clients()) >= n >= 1)
    yield server, dash, c
    c.close()


def send(c: Client, **message) -> None:
    c.ws.send(msgspec.msgpack.encode(message))


def notes(msgs: list[dict]) -> str:
    return " | ".join(m.get("props", {}).get("title", "") + ": " + m.get("props", {}).get("body", "")
                      for m in msgs if "Notification" in str(m.get("type")))


def wait_note(c: Client, needle: str, or_else=lambda msgs: False) -> str:
    """The tab's notifications once one says ``needle`` -- or once ``or_else(messages)`` shows
    the message was taken instead (so old code fails at once rather than at the ceiling)."""
    msgs = c.drain_until(lambda ms: needle in notes(ms) or or_else(ms))
    assert needle in notes(msgs), notes(msgs) or [m.get("type") for m in msgs][-20:]
    return notes(msgs)


def acked(msgs: list[dict]) -> bool:
    """viser took a file part (it acknowledges each one it buffers)."""
    return any(m.get("type") == "FileTransferPartAck" for m in msgs)


def start_upload(c: Client, uuid: str, transfer: str, name: str = "setup.toml", size: int = 10, parts: int = 1) -> None:
    send(c, type="FileTransferStartUpload", source_component_uuid=uuid, transfer_uuid=transfer, filename=name,
         mime_type="text/plain", part_count=parts, size_bytes=size)


def part(c: Client, uuid: str, transfer: str, index: int, content: bytes) -> None:
    send(c, type="FileTransferPart", source_component_uuid=uuid, transfer_uuid=transfer, part_index=index,
         content=content)


# -- case 4: the share tunnel ------------------------------------------------------------------

def test_share_url_request_is_refused_and_no_tunnel_is_built(tab):
    server, dash, c = tab
    StubTunnel.built.clear()
    send(c, type="ShareUrlRequest")
    wait_note(c, "share links are off", or_else=lambda msgs: bool(StubTunnel.built))
    assert not StubTunnel.built                  # viser never got to build one
    assert server.message_gate.refused["ShareUrlRequest"] >= 1


def test_message_types_the_page_does_not_use_are_refused(tab):
    server, dash, c = tab
    # (CommandTriggerMessage is used since the hotkeys: Space / Backspace are viser commands)
    send(c, type="GuiButtonHoldMessage", uuid=viser_private.uuid_of(dash.controls.export), frequency=1000.0)
    wait_note(c, "does not use GuiButtonHoldMessage")
    assert wait_until(lambda: server.message_gate.refused["GuiButtonHoldMessage"] >= 1)


# -- case 3: a file transfer into a slider -----------------------------------------------------

def test_file_transfer_to_a_slider_is_refused_and_the_run_goes_on(tab):
    server, dash, c = tab
    slider = dash.controls.exaggeration
    value = slider.value
    uuid = viser_private.uuid_of(slider)
    start_upload(c, uuid, "t-slider", size=3, parts=1)
    part(c, uuid, "t-slider", 0, b"abc")
    wait_note(c, "only to “load setup”", or_else=lambda msgs: acked(msgs) or dash.sim.error is not None)
    f = dash.sim.frames
    assert wait_until(lambda: dash.sim.frames >= f + 3)
    assert dash.sim.error is None and dash.sim.running
    assert slider.value == value


def test_a_bad_value_for_a_page_request_stops_at_the_caller():
    q = RequestQueue({})
    for kind, bad in ((Kind.EXAGGERATION, object()), (Kind.EXAGGERATION, float("nan")), (Kind.SPEED, 0.0),
                      (Kind.WINDOW, "1 s"), (Kind.PRESENT, "yes"), (Kind.SYSTEM, 3)):
        with pytest.raises(ValueError):
            q.command(kind, bad)
    assert q.take() is None
    q.command(Kind.EXAGGERATION, 20)
    assert q.take().value == 20.0


# -- case 5 and 11: uploads bounded and explained ------------------------------------------------

def test_an_upload_over_the_limit_is_refused_before_anything_is_buffered(tab):
    server, dash, c = tab
    up = viser_private.uuid_of(dash.setup.upload)
    start_upload(c, up, "t-big", size=200_000_000, parts=200)
    part(c, up, "t-big", 0, b"x" * 900_000)
    wait_note(c, "a setup file is at most 1000 kB", or_else=acked)
    assert "t-big" not in server.gui._current_file_upload_states     # nothing of it buffered
    # declared small, sent big: refused at the part that goes over, the parts so far dropped
    start_upload(c, up, "t-liar", size=1000, parts=2)
    part(c, up, "t-liar", 0, b"x" * 600)
    part(c, up, "t-liar", 1, b"x" * 600)
    wait_note(c, "larger than the 1000 bytes it declared")
    assert "t-liar" not in server.gui._current_file_upload_states     # viser's buffer for it is gone too
    assert server.message_gate.open_transfers == 0 and server.message_gate.buffered_bytes() == 0


@pytest.mark.parametrize("name, size, sent, needle", [
    ("x" * 5000 + ".toml", 3, b"a=1", "5005 characters long"),
    ("bad\x00name.toml", 3, b"a=1", "control characters"),
    ("short.toml", 100, b"a = 1\n", "6 bytes arrived, it declared 100"),
])
def test_a_bad_upload_shows_a_clear_message_in_its_tab(tab, name, size, sent, needle):
    server, dash, c = tab
    up = viser_private.uuid_of(dash.setup.upload)
    values = dict(dash.runs["bearing"].values)
    start_upload(c, up, f"t-{needle[:8]}", name=name, size=size, parts=1)
    part(c, up, f"t-{needle[:8]}", 0, sent)
    text = wait_note(c, needle, or_else=acked)
    assert len(text) < 2 * MAX_SHOWN_CHARS
    assert dash.runs["bearing"].values == values


def test_a_good_upload_still_loads(tab):
    server, dash, c = tab
    up = viser_private.uuid_of(dash.setup.upload)
    body = b'base = "xu2017"\n[params]\nkp = 0.45\n'
    start_upload(c, up, "t-good", name="good.toml", size=len(body), parts=1)
    part(c, up, "t-good", 0, body)
    assert wait_until(lambda: dash.runs["bearing"].sim.values["kp"] == 0.45)
    dash.sim.command("paper_values")
    assert wait_until(lambda: dash.runs["bearing"].sim.values["kp"] == 0.4)


# -- case 6: export limits that a reconnection does not reset -------------------------------------

def test_export_limits_survive_reconnection(live):
    server, dash = live
    origin = f"http://127.0.0.1:{server.get_port()}"
    export = viser_private.uuid_of(dash.controls.export)
    n = dash.exporter.exports
    first = Client(server, origin=origin)
    first.drain(0.5)
    first.send_value(export, True)
    assert wait_until(lambda: dash.exporter.exports == n + 1)
    assert dash.exporter.wait_idle(CEILING_S)
    first.close()                                  # reconnect: a new connection, the same browser
    again = Client(server, origin=origin)
    again.drain(0.5)
    again.send_value(export, True)
    wait_note(again, "this browser")
    assert dash.exporter.wait_idle(CEILING_S) and dash.exporter.exports == n + 1
    again.close()


# -- case 11: headers, long texts, the IPv6 address ----------------------------------------------

def test_responses_carry_csp_and_frame_options(live):
    server, _ = live
    resp = urllib.request.urlopen(f"http://127.0.0.1:{server.get_port()}/", timeout=CEILING_S)
    assert "frame-ancestors 'none'" in resp.headers["Content-Security-Policy"]
    assert resp.headers["X-Frame-Options"] == "DENY"


def test_error_text_is_clipped_and_literal(live):
    _, dash = live
    assert len(clip("x" * 110_000)) < MAX_SHOWN_CHARS + 40
    shown = literal("<b>{alert(1)}</b> **x** `y` [z](http://e.example)")
    assert not any(ch in shown for ch in "<>{}*`[]()"), shown
    dash._show_error("Traceback\n" + "y" * 110_000)
    assert len(dash.error.content) < 3000
    dash._show_error(None)


def test_ipv6_address_is_bracketed():
    assert address("::1", 8792) == "http://[::1]:8792"
    assert address("127.0.0.1", 8792) == "http://127.0.0.1:8792"
    assert address("0.0.0.0", 8792) == "http://127.0.0.1:8792"


# -- issue 19: viser's private API checked at start-up ------------------------------------------

def test_start_up_fails_with_one_line_when_viser_moved_something(monkeypatch):
    monkeypatch.delattr(viser_private._messages, "FileTransferPart")
    with pytest.raises(viser_private.UnsupportedViser) as info:
        open_server("127.0.0.1", 0)
    text = str(info.value)
    assert text == (f"viser {viser.__version__} is not supported: viser._messages.FileTransferPart moved; "
                    "this dashboard was tested with viser 1.1.x")
    assert "\n" not in text


def test_start_up_check_of_a_built_server(monkeypatch):
    built = viser.ViserServer.__init__

    def without_lookup(self, *args, **kwargs):   # a viser whose GUI keeps its inputs elsewhere
        built(self, *args, **kwargs)
        del self.gui._gui_input_handle_from_uuid

    monkeypatch.setattr(viser.ViserServer, "__init__", without_lookup)
    with pytest.raises(viser_private.UnsupportedViser, match="GuiApi._gui_input_handle_from_uuid moved"):
        open_server("127.0.0.1", 0)


def test_the_cli_says_it_in_one_line(monkeypatch, capsys):
    from maglev_core import cli

    monkeypatch.delattr(viser_private._messages, "GuiUpdateMessage")
    assert cli.main(["dashboard", "--port", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "is not supported: viser._messages.GuiUpdateMessage moved" in err, err


def test_name_checks():
    assert message_gate.name_problem("a.toml") is None
    assert "control" in message_gate.name_problem("a\x00.toml")
    assert "characters long" in message_gate.name_problem("a" * 300)


def test_a_connection_that_never_reads_is_ended(live):
    """The slow consumer (issue 20 case 6): a client that stops reading is ended, a reading
    one is not (app/slow_clients.py, with a short stall time here)."""
    from websockets.sync.client import connect

    from app.slow_clients import SlowClientGuard

    server, dash = live
    port = server.get_port()
    reader = Client(server, origin=f"http://127.0.0.1:{port}")
    stalled = connect(f"ws://127.0.0.1:{port}", subprotocols=[f"viser-v{viser.__version__}"], max_size=None,
                      ping_interval=None, max_queue=1, origin=f"http://127.0.0.1:{port}")   # reads one frame, then stops
    guard = SlowClientGuard(server, stall_s=2.0, check_s=0.2)
    try:
        def ended() -> bool:
            reader.drain(0.1)
            return guard.dropped >= 1
        assert wait_until(ended)
        reader.drain(0.5)
        assert guard.dropped == 1                      # only the one that does not read
        assert reader.ws.protocol.state.name == "OPEN"
    finally:
        guard.stop()
        stalled.close()
        reader.close()
