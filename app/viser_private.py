"""Every use of viser's private API, in this one module, checked when the dashboard starts.

viser offers no public hook for what the trust boundary needs (issues 10, 19, 20), so the
dashboard reaches into it here and nowhere else (``app/`` has no other ``._name`` access on a
viser object). What it uses, all present in viser 1.1.x (:data:`TESTED`):

* ``viser._messages``: the message classes a client may send (:data:`ALLOWED_MESSAGES`) and
  the ``GuiUpdateMessage`` the server sends to put a refused input back;
* ``gui._websock_interface`` with ``register_handler`` / ``unregister_handler`` /
  ``queue_message``, and ``gui._handle_gui_updates``: :func:`take_over_gui_updates` puts
  :class:`app.validation.ClientValueGuard` in place of viser's handler;
* ``gui._gui_input_handle_from_uuid`` and a handle's state ``handle._impl`` (``uuid``,
  ``value``, ``props``, ``removed``, ``is_button``): :func:`input_by_uuid`, :func:`facts`;
* ``gui._current_file_upload_states``: :func:`drop_upload` forgets a refused transfer's parts;
* ``server._websock_server`` (``_handle_incoming_message``, ``on_client_connect``,
  ``on_client_disconnect``, ``_live_connections``, ``_client_state_from_id``) and each client
  connection's ``_handle_incoming_message``: :func:`gate_messages` lets only allowed message
  types reach any handler; :func:`unsent_bytes` and :func:`broadcast_lag` (the broadcast
  buffer's ``generator_cursors``) read what a client has not taken yet, :func:`drop_connection`
  ends one that does not read (``_background_event_loop``, the connection's transport);
* an image handle's ``_data`` property (the encoded bytes its ``image`` setter writes):
  :func:`set_image_bytes` (app/orbit_chart.py encodes its own palette PNG);
* a slider handle's ``_marks`` and ``viser._messages.GuiSliderMark``: :func:`set_slider_marks`
  (app/tracks.py redraws the stable range on a track);
* the client page its package ships, ``client/build/index.html``: :func:`client_page`
  (app/motion_export.py embeds a ``.viser`` recording in it);
* the one ``websockets.asyncio.server.serve`` call in ``viser.infra.WebsockServer``'s
  ``_background_worker``: :func:`serving` wraps it to add hooks (Origin/Host checks, message
  size, response headers; app/origin_guard.py says which).

:func:`check_library` (before the server is built) and :func:`check_server` (right after)
raise :class:`UnsupportedViser` with one line naming what moved, e.g. ``viser 1.2.0 is not
supported: GuiApi._gui_input_handle_from_uuid moved; this dashboard was tested with viser
1.1.x``; ``maglev dashboard`` prints it and exits 2. pyproject.toml pins ``viser>=1.1,<1.2``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import inspect
import pathlib
import threading
import typing
from dataclasses import dataclass
from typing import Any, Callable, Iterator

import viser
import websockets.asyncio.server
from viser import _gui_handles, _messages
from viser import infra as _infra

#: the viser minor version this module was written against
TESTED = "1.1"

#: the client message types the dashboard uses: GUI values, an uploaded setup, the camera
#: (viser counts a tab as a client after its first camera message), the hotkeys' commands
#: (Space, Backspace: app/panels.py). Anything else a client
#: may send (share-URL requests, command palette, forms, button holds, scene clicks and
#: pointers, transform controls, renders, local storage) is refused: app/message_gate.py.
ALLOWED_MESSAGES = frozenset({"GuiUpdateMessage", "FileTransferStartUpload", "FileTransferPart",
                              "ViewerCameraMessage", "CommandTriggerMessage"})


class UnsupportedViser(RuntimeError):
    """The installed viser lacks something this module uses (one line)."""


def _unsupported(what: str) -> UnsupportedViser:
    return UnsupportedViser(f"viser {viser.__version__} is not supported: {what} moved; "
                            f"this dashboard was tested with viser {TESTED}.x")


def _need(obj: Any, name: str, where: str) -> Any:
    try:
        return getattr(obj, name)
    except AttributeError:
        raise _unsupported(f"{where}.{name}") from None


# -- the checks --------------------------------------------------------------------------

#: handle-state fields :func:`facts` reads
_STATE_FIELDS = ("uuid", "value", "props", "removed", "is_button")


def check_library() -> None:
    """What can be checked before a server exists: the message classes, the handle state's
    fields, the image handle's bytes, the serve call viser's websocket server makes."""
    for name in (*ALLOWED_MESSAGES, "GuiUpdateMessage", "Message"):
        _need(_messages, name, "viser._messages")
    fields = {f.name for f in dataclasses.fields(_need(_gui_handles, "_GuiHandleState", "viser._gui_handles"))}
    for name in _STATE_FIELDS:
        if name not in fields:
            raise _unsupported(f"_GuiHandleState.{name}")
    props = _need(_messages, "GuiImageProps", "viser._messages")
    if "_data" not in typing.get_type_hints(props):
        raise _unsupported("GuiImageProps._data (an image handle's bytes)")
    _need(_messages, "GuiSliderMark", "viser._messages")
    if "_marks" not in typing.get_type_hints(_need(_messages, "GuiSliderProps", "viser._messages")):
        raise _unsupported("GuiSliderProps._marks (a slider's marks)")
    worker = _need(_infra.WebsockServer, "_background_worker", "viser.infra.WebsockServer")
    try:
        source = inspect.getsource(worker)
    except (OSError, TypeError):
        source = ""
    if "websockets.asyncio.server.serve(" not in source:
        raise _unsupported("the websockets serve call of WebsockServer._background_worker")
    _need(_infra.WebsockClientConnection, "_handle_incoming_message", "viser.infra.WebsockClientConnection")
    client_page()


def client_page() -> str:
    """viser's client: the one self-contained HTML file its package serves (``client/build``);
    it plays a ``.viser`` recording named by its ``playbackPath`` query parameter."""
    path = pathlib.Path(viser.__file__).parent / "client" / "build" / "index.html"
    try:
        page = path.read_text(encoding="utf-8")
    except OSError:
        raise _unsupported("client/build/index.html (its client page)") from None
    if "<head>" not in page:
        raise _unsupported("client/build/index.html's <head>")
    return page


def check_server(server: Any) -> None:
    """What only a built server has (its GUI API's private members, its websocket server's)."""
    gui = server.gui
    iface = _need(gui, "_websock_interface", "GuiApi")
    for name in ("register_handler", "unregister_handler", "queue_message", "_incoming_handlers"):
        _need(iface, name, "GuiApi._websock_interface")
    inner = _need(gui, "_handle_gui_updates", "GuiApi")
    if inner not in iface._incoming_handlers.get(_messages.GuiUpdateMessage, []):
        raise _unsupported("GuiApi._handle_gui_updates (as the GuiUpdateMessage handler)")
    if not isinstance(_need(gui, "_gui_input_handle_from_uuid", "GuiApi"), dict):
        raise _unsupported("GuiApi._gui_input_handle_from_uuid")
    if not isinstance(_need(gui, "_current_file_upload_states", "GuiApi"), dict):
        raise _unsupported("GuiApi._current_file_upload_states")
    ws = _need(server, "_websock_server", "ViserServer")
    for name in ("_handle_incoming_message", "on_client_connect", "on_client_disconnect",
                 "_live_connections", "_client_state_from_id", "_broadcast_buffer", "_background_event_loop"):
        _need(ws, name, "ViserServer._websock_server")
    for name in ("generator_cursors", "message_counter", "message_from_id", "buffer_lock"):
        _need(ws._broadcast_buffer, name, "WebsockServer._broadcast_buffer")


# -- GUI inputs ----------------------------------------------------------------------------

@dataclass(frozen=True)
class InputFacts:
    """What the value guard reads of an input."""

    uuid: str
    value: Any
    label: str
    options: tuple | None
    low: float | None
    high: float | None
    is_button: bool
    removed: bool


def uuid_of(handle: Any) -> str:
    return handle._impl.uuid


def facts(handle: Any) -> InputFacts:
    impl = handle._impl
    props = getattr(impl, "props", None)
    options = getattr(props, "options", None)
    return InputFacts(impl.uuid, impl.value, str(getattr(props, "label", "") or "input"),
                      tuple(options) if isinstance(options, (tuple, list)) else None,
                      getattr(props, "min", None), getattr(props, "max", None), bool(impl.is_button), bool(impl.removed))


def input_by_uuid(gui: Any, uuid: Any) -> Any | None:
    """The live input handle of ``uuid`` (None: no such input, or removed)."""
    handle = gui._gui_input_handle_from_uuid.get(uuid) if isinstance(uuid, str) else None
    if handle is None or handle._impl.removed:
        return None
    return handle


def take_over_gui_updates(gui: Any, handler: Callable) -> Callable:
    """Put ``handler(client_id, message)`` in place of viser's GuiUpdateMessage handler;
    returns viser's, which ``handler`` calls for a value it lets through."""
    iface, inner = gui._websock_interface, gui._handle_gui_updates
    iface.unregister_handler(_messages.GuiUpdateMessage, inner)
    iface.register_handler(_messages.GuiUpdateMessage, handler)
    return inner


def send_value(gui: Any, handle: Any) -> None:
    """Send the input's value in use to every tab (a refused value put back)."""
    impl = handle._impl
    gui._websock_interface.queue_message(_messages.GuiUpdateMessage(impl.uuid, {"value": impl.value}))


def drop_upload(gui: Any, transfer_uuid: str) -> None:
    """Forget the parts viser buffered for this upload (refused midway)."""
    gui._current_file_upload_states.pop(transfer_uuid, None)


def set_image_bytes(handle: Any, data: bytes) -> None:
    """An image handle shows ``data`` (PNG bytes encoded by the caller)."""
    handle._data = data


def set_slider_marks(handle: Any, marks: tuple) -> None:
    """A slider's marks after it was made (``add_slider(marks=…)`` takes them only at creation):
    ``marks`` as ``add_slider`` takes them, values or ``(value, label)`` pairs."""
    handle._marks = tuple(_messages.GuiSliderMark(value=float(m[0]), label=m[1]) if isinstance(m, tuple)
                          else _messages.GuiSliderMark(value=float(m), label=None) for m in marks)


# -- incoming messages -----------------------------------------------------------------------

def message_type(message: Any) -> str:
    return type(message).__name__


def gate_messages(server: Any, decide: Callable[[int, Any], bool]) -> None:
    """Every message a client sends reaches viser's handlers only if ``decide(client_id,
    message)`` is true (server-wide handlers: GUI, uploads, share URL); a client connection's
    own handlers (the camera) see only :data:`ALLOWED_MESSAGES` types. ``decide`` runs on
    viser's event loop, once per message."""
    ws = server._websock_server
    inner = ws._handle_incoming_message

    async def gated(client_id: int, message: Any) -> None:
        if decide(client_id, message):
            await inner(client_id, message)

    ws._handle_incoming_message = gated

    def connected(conn: Any) -> None:
        own = conn._handle_incoming_message

        async def gated_own(client_id: int, message: Any) -> None:
            if type(message).__name__ in ALLOWED_MESSAGES:
                await own(client_id, message)

        conn._handle_incoming_message = gated_own

    ws.on_client_connect(connected)


def on_connection_closed(server: Any, callback: Callable[[int], None]) -> None:
    """``callback(client_id)`` when any websocket connection ends (also one that never
    became a viser client)."""
    server._websock_server.on_client_disconnect(lambda conn: callback(conn.client_id))


def remote_host(server: Any, client_id: int) -> str | None:
    """The address a client connects from (None: gone)."""
    conn = server._websock_server._live_connections.get(client_id)
    address = getattr(conn, "remote_address", None)
    return str(address[0]) if address else None


def unsent_bytes(server: Any, client_id: int) -> int:
    """Bytes queued for ``client_id`` and not yet taken by its socket: file parts waiting in
    viser's per-client buffer plus the socket's write buffer (0: gone)."""
    ws = server._websock_server
    state = ws._client_state_from_id.get(client_id)
    conn = ws._live_connections.get(client_id)
    if state is None or conn is None:
        return 0
    buffer = state.message_buffer
    with buffer.buffer_lock:
        queued = [m for m in buffer.message_from_id.values() if type(m).__name__ == "FileTransferPart"]
    pending = sum(len(m.content) for m in queued)
    transport = getattr(conn, "transport", None)
    try:
        pending += transport.get_write_buffer_size() if transport is not None else 0
    except (AttributeError, RuntimeError):
        pass
    return pending


def broadcast_lag(server: Any, client_id: int) -> int | None:
    """How many broadcast messages ``client_id``'s connection has not taken yet (None: gone or
    not started): a reading client stays within a window or two; one that does not read falls
    further behind with every frame."""
    ws = server._websock_server
    buffer = getattr(ws, "_broadcast_buffer", None)
    cursor = buffer.generator_cursors.get(client_id) if buffer is not None else None
    if cursor is None or client_id not in ws._live_connections:
        return None
    return max(0, buffer.message_counter - 1 - cursor)


def connection_ids(server: Any) -> list[int]:
    return list(server._websock_server._live_connections)


def drop_connection(server: Any, client_id: int) -> None:
    """End a connection at once (its socket aborted: a client that does not read cannot take a
    closing handshake either); viser then forgets the client as on any disconnect."""
    ws = server._websock_server
    conn = ws._live_connections.get(client_id)
    loop = getattr(ws, "_background_event_loop", None)
    transport = getattr(conn, "transport", None)
    if transport is not None and loop is not None and not loop.is_closed():
        loop.call_soon_threadsafe(transport.abort)


# -- the websockets serve call ------------------------------------------------------------------

@dataclass
class ServeHooks:
    """What :func:`serving` adds to the websocket server viser builds."""

    process_request: Callable | None = None    # (connection, request) -> Response | None, before viser's
    process_response: Callable | None = None   # (connection, request, response) -> response
    max_size: int | None = None
    create_connection: type | None = None


_lock = threading.Lock()
_original_serve: Callable[..., Any] | None = None
#: hooks of servers being constructed, by the (host, port) they asked for
_pending: dict[tuple[str, int], ServeHooks] = {}
#: the same for each started server, by its websocket handler (viser retries other ports with it)
_by_handler: dict[Any, ServeHooks] = {}


def _chained(hooks: ServeHooks, inner: Callable | None) -> Callable:
    def process_request(connection: Any, request: Any):
        if hooks.process_request is not None and (own := hooks.process_request(connection, request)) is not None:
            return own
        return inner(connection, request) if inner is not None else None
    return process_request


def _install() -> None:
    global _original_serve
    with _lock:
        if _original_serve is not None:
            return
        original = websockets.asyncio.server.serve

        def serve(handler: Any, host: Any = None, port: Any = None, *args: Any,
                  process_request: Callable | None = None, **kwargs: Any):
            with _lock:
                hooks = _by_handler.get(handler) or _pending.pop((str(host), int(port or 0)), None)
                if hooks is not None:
                    _by_handler[handler] = hooks
            if hooks is not None:
                process_request = _chained(hooks, process_request)
                if hooks.max_size is not None:
                    kwargs["max_size"] = hooks.max_size
                if hooks.create_connection is not None:
                    kwargs.setdefault("create_connection", hooks.create_connection)
                if hooks.process_response is not None:
                    kwargs.setdefault("process_response", hooks.process_response)
            return original(handler, host, port, *args, process_request=process_request, **kwargs)

        _original_serve = original
        websockets.asyncio.server.serve = serve


@contextlib.contextmanager
def serving(hooks: ServeHooks, host: str, port: int) -> Iterator[None]:
    """Construct ``ViserServer(host=host, port=port)`` inside this block to add ``hooks`` to
    its websocket server (viser starts it on its own thread before the constructor returns).
    A server built in the block without the hooks taking hold is :class:`UnsupportedViser`."""
    _install()
    key = (str(host), int(port))
    with _lock:
        _pending[key] = hooks
    try:
        yield
    except BaseException:
        with _lock:
            _pending.pop(key, None)
        raise
    with _lock:
        missed = _pending.pop(key, None) is not None
    if missed:
        raise _unsupported("the websockets serve call of WebsockServer._background_worker")


def forget(hooks: ServeHooks) -> None:
    """Drop a stopped server's entry."""
    with _lock:
        for h in [h for h, x in _by_handler.items() if x is hooks]:
            del _by_handler[h]
