"""Which client messages reach viser at all (issue 20): an allow-list, and bounded uploads.

Every message a tab sends passes :meth:`MessageGate.decide` before any of viser's handlers
(:func:`app.viser_private.gate_messages`):

* its type must be one the dashboard uses (:data:`app.viser_private.ALLOWED_MESSAGES`: GUI
  values, an uploaded setup, the camera). Anything else is dropped; a share-URL request (viser
  would open a public tunnel to share.viser.studio) and any other refused type get a note in
  the sending tab (at most one per type per :data:`NOTE_EVERY_S`, so a flood is not echoed);
* a file transfer may go only to an upload control registered with :meth:`accept_uploads`
  (viser hands an upload to *any* input: a slider's value became an ``UploadedFile``), with a
  name of at most :data:`MAX_NAME_CHARS` printable characters and a declared size within that
  control's limit, checked before anything is buffered. Its parts must belong to that
  transfer, that tab and that control, and never add up to more than the declared size; a
  complete file of another size is refused. A refused transfer's parts are dropped at once and
  the tab says why. At most :data:`MAX_TRANSFERS` transfers are open at a time (one per tab),
  so buffered uploads never exceed ``MAX_TRANSFERS ×`` the control's limit; an open transfer
  is forgotten when its tab goes or after :data:`TRANSFER_TIMEOUT_S`.

GUI values are then checked one by one by :class:`app.validation.ClientValueGuard`.
"""

from __future__ import annotations

import threading
import time
from collections import Counter, deque
from dataclasses import dataclass, field
from typing import Any

from . import viser_private
from .text import clip

#: longest accepted upload file name (characters)
MAX_NAME_CHARS = 255
#: open uploads at a time, over all tabs (one per tab)
MAX_TRANSFERS = 4
#: an open upload with no new part for this long is forgotten
TRANSFER_TIMEOUT_S = 60.0
#: at most one note per refused message type and tab in this time
NOTE_EVERY_S = 10.0

_WHY_TYPE = {
    "ShareUrlRequest": "share links are off on this server (it serves this machine only; nothing goes out)",
    "ShareUrlDisconnect": "share links are off on this server",
}


@dataclass
class _Transfer:
    client_id: int
    control: str
    name: str
    declared: int
    parts: int
    seen: set = field(default_factory=set)
    received: int = 0
    touched: float = field(default_factory=time.monotonic)


def _is_count(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def name_problem(name: Any) -> str | None:
    """Why an upload's file name is refused (None: fine)."""
    if not isinstance(name, str) or not name:
        return "the file has no name"
    if len(name) > MAX_NAME_CHARS:
        return f"its name is {len(name)} characters long (at most {MAX_NAME_CHARS})"
    if any(ord(c) < 32 or ord(c) == 127 for c in name):
        return "its name contains control characters (a NUL or the like)"
    return None


def start_problem(m: Any, limit: int) -> str | None:
    """Why an upload announced by ``m`` (a FileTransferStartUpload) is refused (None: fine)."""
    why = name_problem(m.filename)
    if why is not None:
        return why
    if not (_is_count(m.size_bytes) and _is_count(m.part_count)):
        return "its declared size is not a number of bytes"
    if m.size_bytes > limit:
        return f"it is {m.size_bytes / 1000:.0f} kB; a setup file is at most {limit // 1000} kB"
    if (m.part_count == 0) != (m.size_bytes == 0) or m.part_count > m.size_bytes:
        return f"its declared size ({m.size_bytes} bytes in {m.part_count} parts) does not add up"
    if not (isinstance(m.transfer_uuid, str) and 0 < len(m.transfer_uuid) <= 64):
        return "its transfer has no proper id"
    if not isinstance(m.mime_type, str) or len(m.mime_type) > 200:
        return "its file type is not text"
    return None


class MessageGate:
    def __init__(self, server: Any):
        self.server = server
        self._uploads: dict[str, int] = {}            # upload control uuid -> largest file, bytes
        self._transfers: dict[str, _Transfer] = {}
        self._noted: dict[tuple[int, str], float] = {}
        self._lock = threading.Lock()
        #: refused message types (counts) and the newest refusals: (client id, type, why)
        self.refused: Counter = Counter()
        self.refusals: deque[tuple[int, str, str]] = deque(maxlen=200)
        viser_private.gate_messages(server, self.decide)
        viser_private.on_connection_closed(server, self._closed)

    def accept_uploads(self, handle: Any, max_bytes: int) -> None:
        """Let file transfers go to this upload control, files up to ``max_bytes``."""
        self._uploads[viser_private.uuid_of(handle)] = int(max_bytes)

    @property
    def open_transfers(self) -> int:
        return len(self._transfers)

    def buffered_bytes(self) -> int:
        """Bytes of uploads received and not yet complete (what viser holds for them)."""
        with self._lock:
            return sum(t.received for t in self._transfers.values())

    # -- viser's event loop ------------------------------------------------------------
    def decide(self, client_id: int, message: Any) -> bool:
        kind = viser_private.message_type(message)
        if kind not in viser_private.ALLOWED_MESSAGES:
            self._refuse(client_id, kind, _WHY_TYPE.get(kind, f"this page does not use {kind} messages"))
            return False
        if kind == "FileTransferStartUpload":
            return self._start(client_id, message)
        if kind == "FileTransferPart":
            return self._part(client_id, message)
        return True

    def _start(self, client_id: int, m: Any) -> bool:
        limit = self._uploads.get(m.source_component_uuid) if isinstance(m.source_component_uuid, str) else None
        if limit is None:
            return self._refuse(client_id, "FileTransferStartUpload", "files can be sent only to “load setup”")
        shown = clip(m.filename if isinstance(m.filename, str) else "?", 60)
        why = start_problem(m, limit)
        now = time.monotonic()
        with self._lock:
            for tid in [t for t, x in self._transfers.items()
                        if x.client_id == client_id or now - x.touched > TRANSFER_TIMEOUT_S]:
                self._drop(tid)                  # a tab's new upload replaces its unfinished one
            if why is None and (m.transfer_uuid in self._transfers or len(self._transfers) >= MAX_TRANSFERS):
                why = "other uploads are in progress; try again in a moment"
            if why is None:
                self._transfers[m.transfer_uuid] = _Transfer(client_id, m.source_component_uuid, m.filename,
                                                             m.size_bytes, m.part_count)
                return True
        return self._refuse(client_id, "FileTransferStartUpload", f"{shown!r} is not loaded: {why}", upload=True)

    def _part(self, client_id: int, m: Any) -> bool:
        with self._lock:
            t = self._transfers.get(m.transfer_uuid) if isinstance(m.transfer_uuid, str) else None
            if t is None or t.client_id != client_id:
                why, note = "a file part of no upload in progress", False
            elif m.source_component_uuid != t.control:
                why, note = "a file part addressed to another control", True
            elif not isinstance(m.content, (bytes, bytearray, memoryview)) or not _is_count(m.part_index) \
                    or m.part_index >= t.parts or m.part_index in t.seen:
                why, note = "a malformed or repeated file part", True
            elif t.received + len(m.content) > t.declared:
                why, note = f"{t.name!r} is not loaded: it is larger than the {t.declared} bytes it declared", True
            else:
                t.seen.add(m.part_index)
                t.received += len(m.content)
                t.touched = time.monotonic()
                if len(t.seen) < t.parts:
                    return True
                if t.received == t.declared:
                    del self._transfers[m.transfer_uuid]
                    return True
                why, note = f"{t.name!r} is not loaded: {t.received} bytes arrived, it declared {t.declared}", True
            if t is not None and note:
                self._drop(m.transfer_uuid)
        return self._refuse(client_id, "FileTransferPart", why, notify=note, upload=True)

    def _drop(self, transfer_uuid: str) -> None:
        """Forget a transfer (lock held) and the parts viser buffered for it."""
        self._transfers.pop(transfer_uuid, None)
        viser_private.drop_upload(self.server.gui, transfer_uuid)

    def _closed(self, client_id: int) -> None:
        with self._lock:
            for tid in [t for t, x in self._transfers.items() if x.client_id == client_id]:
                self._drop(tid)
            for key in [k for k in self._noted if k[0] == client_id]:
                del self._noted[key]

    def _refuse(self, client_id: int, kind: str, why: str, notify: bool = True, upload: bool = False) -> bool:
        why = clip(why)
        with self._lock:
            self.refused[kind] += 1
            self.refusals.append((client_id, kind, why))
            now = time.monotonic()
            key = (client_id, why if upload else kind)
            if not notify or now - self._noted.get(key, -NOTE_EVERY_S) < NOTE_EVERY_S:
                return False
            self._noted[key] = now
        client = self.server.get_clients().get(client_id)
        if client is not None:
            client.add_notification("Not loaded" if upload else "Not accepted", why + ".",
                                    auto_close_seconds=10.0, color="red")
        return False


def install(server: Any) -> MessageGate:
    """The server's gate (made once; :func:`app.server.open_server` makes it first)."""
    gate = getattr(server, "message_gate", None)
    if gate is None:
        gate = server.message_gate = MessageGate(server)
    return gate
