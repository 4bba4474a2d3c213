"""A hostile page and a hostile client, over real HTTP and websocket connections to a live
server on a loopback literal address (issue 10): foreign origins and hosts are refused before
any state is sent; every value a client sends is checked against the control's own options
and the parameter's range, a refused one is reported in that tab and changes nothing."""

from __future__ import annotations

import gc
import math
import resource
import time
import urllib.error
import urllib.request

import msgspec
import pytest
import zstandard

viser = pytest.importorskip("viser")

from polling import CEILING_S, wait_until  # noqa: E402
from websockets.exceptions import InvalidStatus  # noqa: E402
from websockets.sync.client import connect  # noqa: E402

from app import origin_guard  # noqa: E402
from app.origin_guard import OriginPolicy, normalise_origin  # noqa: E402
from app.server import open_server, shutdown, start  # noqa: E402

PROTOCOL = f"viser-v{viser.__version__}"




@pytest.fixture(scope="module")
def live():
    server, dash = start(host="127.0.0.1", port=0, allow_origins=("http://proxy.example:9000",))
    assert wait_until(lambda: dash.sim.frames > 3)
    yield server, dash
    shutdown(server, dash)


def url(server, path="/"):
    return f"http://127.0.0.1:{server.get_port()}{path}"


def http_status(server, headers: dict) -> int:
    req = urllib.request.Request(url(server), headers=headers)
    try:
        return urllib.request.urlopen(req, timeout=CEILING_S).status
    except urllib.error.HTTPError as exc:
        return exc.code


class Client:
    """A websocket client that speaks viser's protocol (msgpack messages)."""

    def __init__(self, server, origin: str | None = None):
        port = server.get_port()
        self.ws = connect(f"ws://127.0.0.1:{port}", subprotocols=[PROTOCOL], open_timeout=CEILING_S,
                          max_size=None, ping_interval=None, max_queue=None, **({"origin": origin} if origin else {}))
        self.received = 0
        # viser counts a connection as a client (with a handle for notifications) after its
        # first camera message, as the browser sends on load
        self.ws.send(msgspec.msgpack.encode({
            "type": "ViewerCameraMessage", "wxyz": [1.0, 0.0, 0.0, 0.0], "position": [0.2, -0.3, 0.2],
            "image_height": 700, "image_width": 1000, "fov": 1.0, "near": 0.01, "far": 100.0,
            "look_at": [0.0, 0.0, 0.0], "up_direction": [0.0, 0.0, 1.0]}))

    def send_value(self, uuid: str, value) -> None:
        self.ws.send(msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}}))

    def drain(self, seconds: float = 0.3) -> list[dict]:
        out = []
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            try:
                raw = self.ws.recv(timeout=max(0.01, end - time.monotonic()))
            except TimeoutError:
                break
            self.received += len(raw)
            # viser's frame: 8 bytes msgpack size, 8 bytes compressed size, zstd(msgpack), binary
            n_inner, n_zip = int.from_bytes(raw[:8], "little"), int.from_bytes(raw[8:16], "little")
            inner = zstandard.ZstdDecompressor().decompress(raw[16:16 + n_zip], max_output_size=n_inner)
            out.extend(msgspec.msgpack.decode(inner)["messages"])
        return out

    def drain_until(self, cond, ceiling_s: float = CEILING_S) -> list[dict]:
        """Collect messages until ``cond(messages)`` holds (or the ceiling passes): a loaded
        machine may take longer than any fixed drain to send them."""
        out: list[dict] = []
        end = time.monotonic() + ceiling_s
        while not cond(out) and time.monotonic() < end:
            out.extend(self.drain(0.2))
        return out

    def close(self) -> None:
        self.ws.close()


# -- origin and host ------------------------------------------------------------------------

def test_page_is_served_to_its_own_names_only(live):
    server, _ = live
    port = server.get_port()
    assert http_status(server, {}) == 200
    assert http_status(server, {"Host": f"localhost:{port}"}) == 200
    assert http_status(server, {"Host": "evil.example"}) == 403            # DNS rebinding
    assert http_status(server, {"Host": f"evil.example:{port}"}) == 403
    assert http_status(server, {"Host": f"127.0.0.1:{port + 1}"}) == 403
    assert http_status(server, {"Origin": "http://evil.example"}) == 403
    assert http_status(server, {"Host": "proxy.example:9000"}) == 200      # --allow-origin


def test_cross_origin_websocket_is_refused_before_any_state(live):
    server, dash = live
    n_clients = len(server.get_clients())
    for origin in ("http://evil.example", f"http://evil.example:{server.get_port()}", "null",
                   f"http://127.0.0.1:{server.get_port() + 1}", f"https://127.0.0.1:{server.get_port()}"):
        with pytest.raises(InvalidStatus) as info:
            Client(server, origin=origin)
        assert info.value.response.status_code == 403, origin
        assert b"Forbidden" in info.value.response.body
    assert len(server.get_clients()) == n_clients          # never became a client: nothing sent
    assert any("evil.example" in why for why, _ in server.origin_policy.refused)


def test_own_and_allowed_origins_connect_and_get_state(live):
    server, _ = live
    for origin in (f"http://127.0.0.1:{server.get_port()}", f"http://localhost:{server.get_port()}",
                   "http://proxy.example:9000", None):
        c = Client(server, origin=origin)
        c.drain_until(lambda _: c.received > 10_000)
        assert c.received > 10_000, origin
        c.close()


def test_policy_unit_cases():
    p = OriginPolicy(bind_host="127.0.0.1", allow_origins=("HTTP://Lab.Example:8080/",))
    ok = {"Host": "127.0.0.1:8080"}
    assert p.refusal(ok, ("127.0.0.1", 8080)) is None
    assert p.refusal({"Host": "[::1]:8080"}, ("127.0.0.1", 8080)) is None
    assert p.refusal({**ok, "Origin": "http://lab.example:8080"}, ("127.0.0.1", 8080)) is None
    assert p.refusal({"Host": "lab.example:8080"}, ("127.0.0.1", 8080)) is None
    assert p.refusal({}, ("127.0.0.1", 8080))
    assert p.refusal({"Host": "127.0.0.1:8080@evil"}, ("127.0.0.1", 8080))
    assert p.refusal({**ok, "Origin": "http://127.0.0.1.evil.example:8080"}, ("127.0.0.1", 8080))
    assert normalise_origin("http://a.example:1/") == "http://a.example:1"
    for bad in ("evil.example", "ftp://a", "http://a/path", "http://u@a"):
        with pytest.raises(ValueError):
            normalise_origin(bad)


def test_busy_port_is_an_error_unless_asked_to_move(live):
    from app.binding import BindError, choose_port

    server, _ = live
    busy = server.get_port()
    with pytest.raises(BindError, match="busy"):
        open_server("127.0.0.1", busy)
    assert choose_port("127.0.0.1", busy, next_free=True) > busy
    assert choose_port("127.0.0.1", 0) == 0
    with pytest.raises(BindError, match="not on this machine"):
        choose_port("192.0.2.1", 8080)          # TEST-NET-1: never a local address


# -- values from a client ---------------------------------------------------------------------

def uuid_of(handle) -> str:
    return handle._impl.uuid


def rss_mb() -> float:
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


@pytest.fixture()
def hostile(live):
    server, dash = live
    dash.sim.command("paper_values")
    dash.sim.command("speed", 1.0)
    dash.sim.command("run")
    assert wait_until(lambda: dash.runs["bearing"].sim.values == dash.presets.reference("bearing")
                      and dash.sim.speed == 1.0)
    c = Client(server, origin=f"http://127.0.0.1:{server.get_port()}")
    c.drain(1.0)
    assert wait_until(lambda: len(server.get_clients()) >= 1)
    yield server, dash, c
    c.close()


def refused_with_message(dash, client: Client, n_before: int, needle: str,
                         also=lambda msgs: True) -> list[dict]:
    """The messages up to the refusal's notification (and until ``also(messages)`` holds: the
    snap-back is broadcast, the note is sent to one tab, so they may arrive in either order)."""
    assert wait_until(lambda: len(dash.guard.refusals) > n_before), "not refused"
    def has_note(msgs):
        return any(needle in (m.get("props", {}).get("body", "") + m.get("props", {}).get("title", ""))
                   for m in msgs if "Notification" in str(m.get("type")))

    msgs = client.drain_until(lambda msgs: has_note(msgs) and also(msgs))
    notes = [m for m in msgs if "Notification" in str(m.get("type"))]
    assert any(needle in (m.get("props", {}).get("body", "") + m.get("props", {}).get("title", ""))
               for m in notes), (needle, notes)
    return msgs


HOSTILE_PRESETS = ["/etc/passwd.toml", "../../../../tmp/evil.toml", "assets/presets/xu2017.toml", "nonexistent"]


@pytest.mark.parametrize("value", HOSTILE_PRESETS)
def test_preset_outside_the_list_is_refused(hostile, tmp_path, value):
    server, dash, c = hostile
    evil = tmp_path / "evil.toml"
    evil.write_text('system = "bearing"\nbase = "xu2017"\n[params]\nkp = 0.9\n')
    value = value.replace("/tmp/evil.toml", str(evil)) if "evil" in value else value
    kp = dash.runs["bearing"].values["kp"]
    n = len(dash.guard.refusals)
    c.send_value(uuid_of(dash.controls.preset), value)

    def snaps(msgs):
        return [m for m in msgs if m.get("type") == "GuiUpdateMessage" and m.get("uuid") == uuid_of(dash.controls.preset)]
    msgs = refused_with_message(dash, c, n, "not one of this list", also=snaps)
    assert dash.runs["bearing"].values["kp"] == kp
    assert dash.controls.preset.value in dash.presets.labels
    snap = snaps(msgs)
    assert snap and snap[-1]["updates"]["value"] == dash.controls.preset.value   # snapped back, every tab
    assert "Traceback" not in dash.error.content and not dash.error.visible


def test_speed_1000x_is_refused(hostile):
    server, dash, c = hostile
    n = len(dash.guard.refusals)
    c.send_value(uuid_of(dash.controls.speed), "1000×")
    refused_with_message(dash, c, n, "not one of this list")
    f = dash.sim.frames        # two frames later, anything queued before the refusal is applied
    assert wait_until(lambda: dash.sim.frames >= f + 2)
    assert dash.sim.speed == 1.0 and dash.controls.speed.value == "1×"


@pytest.mark.parametrize("value", [math.nan, math.inf, -5.0, "-5", "0x10", "1,5", "1e308", "٣", [1, 2], None])
def test_bad_gain_values_are_refused_and_change_nothing(hostile, value):
    server, dash, c = hostile
    h = dash.views["bearing"].controls.handles["kp"]
    kp, shown = dash.runs["bearing"].values["kp"], h.value
    n = len(dash.guard.refusals)
    c.send_value(uuid_of(h), value)
    refused_with_message(dash, c, n, "Not applied")
    assert dash.runs["bearing"].values["kp"] == kp and dash.runs["bearing"].sim.values["kp"] == kp
    assert h.value == shown


def test_nan_into_a_slider_is_refused(hostile):
    server, dash, c = hostile
    n = len(dash.guard.refusals)
    # the plot window is a list of choices now (issue 11): NaN and unlisted values are refused
    c.send_value(uuid_of(dash.controls.window), math.nan)
    refused_with_message(dash, c, n, "not text")
    c.send_value(uuid_of(dash.controls.window), "1e9 s")
    refused_with_message(dash, c, n + 1, "choices")
    assert math.isfinite(dash.settings["bearing"].window_s) and dash.settings["bearing"].window_s <= 2.0


def test_only_values_can_be_changed(hostile):
    server, dash, c = hostile
    n = len(dash.guard.refusals)
    c.ws.send(msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": uuid_of(dash.controls.preset),
                                      "updates": {"options": ["/etc/passwd.toml"]}}))
    refused_with_message(dash, c, n, "only a value")


def test_typed_scientific_notation_sets_kd_exactly(hostile):
    server, dash, c = hostile
    h = dash.views["bearing"].controls.handles["kd"]
    c.send_value(uuid_of(h), "5E-4")
    assert wait_until(lambda: dash.runs["bearing"].sim.values["kd"] == 0.0005)
    c.send_value(uuid_of(h), "6.2e-4")
    assert wait_until(lambda: dash.runs["bearing"].sim.values["kd"] == 0.00062)
    assert dash.runs["bearing"].sim.values["kd"] == 0.00062         # exactly, not -6.24 nor 0


def test_long_value_is_refused_with_a_message(hostile):
    server, dash, c = hostile
    h = dash.views["bearing"].controls.handles["kp"]
    n = len(dash.guard.refusals)
    c.send_value(uuid_of(h), "1" * 200_000)
    refused_with_message(dash, c, n, "longer than")
    assert dash.runs["bearing"].values["kp"] == 0.4 and h.value == "0.4"


def test_40_mb_value_ends_that_connection_and_later_tabs_get_no_junk(live):
    """A message over 1 MiB closes the sender's connection before its payload is buffered, with
    a close reason viser's client shows in that tab (code 1002; the browser side:
    tests/test_app_hostile_browser.py); nothing is applied or kept for other tabs."""
    import os

    from websockets.exceptions import ConnectionClosedError

    server, dash = live
    h = dash.views["bearing"].controls.handles["kp"]
    c = Client(server, origin=f"http://127.0.0.1:{server.get_port()}")
    c.drain(1.0)
    gc.collect()
    rss0 = rss_mb()
    junk = msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": uuid_of(h),
                                   "updates": {"value": os.urandom(20_000_000).hex()}})   # 40 MB
    with pytest.raises(ConnectionClosedError) as info:
        c.ws.send(junk)
        c.drain(CEILING_S)
    assert info.value.rcvd is not None and info.value.rcvd.code == 1002
    assert info.value.rcvd.reason == origin_guard.TOO_BIG_REASON
    del junk
    assert dash.runs["bearing"].values["kp"] == 0.4 and h.value == "0.4"
    late = Client(server, origin=f"http://127.0.0.1:{server.get_port()}")
    late.drain(3.0)
    late.close()
    assert late.received < 8_000_000          # the state of the page, not the junk
    gc.collect()
    assert rss_mb() - rss0 < 40, (rss0, rss_mb())   # (the test's own copy is freed; the server kept none)
