"""Connections that stop reading are ended (issue 20: a slow consumer asking for exports).

A client that never reads its socket keeps what viser already took out of its buffers for it
(the window its sender is blocked on, the frames behind it) for as long as the connection
lives; websockets' keepalive only notices after its ping timeout, and a client that answers
pings but reads nothing is never noticed. :class:`SlowClientGuard` looks at every connection
once per :data:`CHECK_S`: a connection is *flowing* when its socket's write buffer is empty and
it is at most :data:`MAX_LAG_MESSAGES` behind the broadcast (a reading tab stays within a
window or two, even while a page loads); one that has not been flowing for
:data:`STALL_S` is ended (the browser's client reconnects by itself if it was only busy).
:func:`flowing` is also what :mod:`app.export` asks before it counts an export as taken.
"""

from __future__ import annotations

import threading
import time
from typing import Any

from . import viser_private

#: seconds between looks
CHECK_S = 1.0
#: a connection not flowing for this long is ended
STALL_S = 30.0
#: broadcast messages a flowing connection may be behind (~4 s of frames)
MAX_LAG_MESSAGES = 1000


def flowing(server: Any, client_id: Any) -> bool | None:
    """Whether the connection takes what it is sent (None: it is gone)."""
    if not isinstance(client_id, int):
        return None
    lag = viser_private.broadcast_lag(server, client_id)
    if lag is None:
        return None
    return lag <= MAX_LAG_MESSAGES and viser_private.unsent_bytes(server, client_id) == 0


class SlowClientGuard:
    def __init__(self, server: Any, stall_s: float = STALL_S, check_s: float = CHECK_S):
        self.server, self.stall_s, self.check_s = server, stall_s, check_s
        self._last_flowing: dict[int, float] = {}
        self.dropped = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="maglev-slow-clients", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(self.check_s):
            try:
                self.check(time.monotonic())
            except Exception as exc:  # noqa: BLE001 - a look that fails is retried next second
                print(f"slow-client check failed: {exc!r}")

    def check(self, now: float) -> None:
        ids = viser_private.connection_ids(self.server)
        for cid in list(self._last_flowing):
            if cid not in ids:
                del self._last_flowing[cid]
        for cid in ids:
            state = flowing(self.server, cid)
            last = self._last_flowing.setdefault(cid, now)
            if state is None or state:
                self._last_flowing[cid] = now
            elif now - last > self.stall_s:
                self.dropped += 1
                del self._last_flowing[cid]
                viser_private.drop_connection(self.server, cid)

    def stop(self) -> None:
        self._stop.set()
