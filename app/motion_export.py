"""A standalone HTML file of the recorded 3D motion (issue 27, "export what you see").

The span — :data:`SPAN_S` of simulated time ending at the moment a tab shows (the present when
live) — is read from the machine's :class:`app.timeline.Timeline` at :data:`FPS` frames per
simulated second and drawn by the dashboard's own scene code (:class:`app.scene_bearing.BearingScene`,
the same ``update`` the live view calls) on a private viser server that no browser is pointed at:
viser's scene serialiser records what that scene sends, frame after frame with
``insert_sleep(1 / FPS)``, as a ``.viser`` recording. The file is viser's own client page (one
self-contained HTML file in the viser package) with the recording embedded: a small script at
the top of the page answers the player's fetch of the recording from the embedded bytes, so the
file plays from a ``file://`` URL with no server (viser's play/pause/scrub bar and its speed
control are the player). About 0.9 MB: the client page is 0.82 MB, 5 s of motion ~0.1 MB.

The private server binds 127.0.0.1 on a free port, has no GUI and lives only while the
recording is made (seconds); it never receives the live scene. Only the bearing is recorded
(its scene and frames); the rotor and the table are not yet (the button says so).

Written by hand only where viser has no API: embedding a recording in its client page
(:func:`app.viser_private.client_page`).
"""

from __future__ import annotations

import base64
import html
import json
import math
import socket
from typing import Any

import numpy as np

from . import scene_render, viser_private
from .export import CsvExporter, Progress

#: simulated seconds recorded, ending at the moment shown (the timeline's full-rate part is 5 s)
SPAN_S = 5.0
#: frames per simulated second (the live view publishes at 30 Hz)
FPS = 30
#: machines whose motion can be recorded
MACHINES = ("bearing",)
#: the recording's name inside the page (the player asks for it by this name)
RECORDING_NAME = "maglev-motion.viser"


def frames(timeline: Any, t_end_s: float, speed_hz: float, spin_slowdown: float,
           span_s: float = SPAN_S, fps: int = FPS) -> list[dict]:
    """The bearing's drawn state at ``fps`` frames per simulated second over ``span_s`` ending at
    ``t_end_s``: ``{"t_s", "x_um", "y_um", "ix_A", "iy_A", "contact", "spin_angle_rad"}`` per frame,
    each from :meth:`Timeline.at` (the sample itself in the full-rate part). The spin angle is
    advanced as the live view does (:meth:`MachineView._spin`: the speed slowed by the scene's
    ``spin_slowdown``, in simulated time)."""
    span = timeline.span()
    if span is None:
        return []
    lo, hi = span
    t1 = min(float(t_end_s), hi)
    t0 = max(lo, t1 - span_s)
    n = int(math.floor((t1 - t0) * fps)) + 1
    out = []
    for t in t0 + np.arange(n) / fps:
        v = timeline.at(float(t))
        if "x_um" not in v:
            continue
        angle = (2 * math.pi * speed_hz / spin_slowdown * (t - t0)) % (2 * math.pi)
        out.append({"t_s": float(v.get("t_s", t)), "x_um": v["x_um"], "y_um": v["y_um"],
                    "ix_A": v.get("ix_A", 0.0), "iy_A": v.get("iy_A", 0.0),
                    "contact": bool(v.get("contact", 0.0) > 0.5), "spin_angle_rad": angle})
    return out


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def recording(values: dict, motion: list[dict], fps: int = FPS, camera: tuple | None = None) -> bytes:
    """The ``.viser`` recording of ``motion`` (:func:`frames`) drawn by the bearing's own scene."""
    import viser

    from .scene_bearing import BearingFrame, BearingScene

    server = viser.ViserServer(host="127.0.0.1", port=_free_port(), verbose=False)
    try:
        scene_render.configure(server)
        scene = BearingScene(server, values)
        if camera is not None:
            server.initial_camera.position, server.initial_camera.look_at = camera
        rec = server.get_scene_serializer()
        for f in motion:
            scene.update(BearingFrame(f["x_um"], f["y_um"], f["ix_A"], f["iy_A"], f["spin_angle_rad"], f["contact"]))
            rec.insert_sleep(1.0 / fps)
        return rec.serialize()
    finally:
        server.stop()


def standalone_html(data: bytes, title: str) -> bytes:
    """viser's client page playing ``data`` (a ``.viser`` recording) with no server: the page's
    first script answers the player's fetch of :data:`RECORDING_NAME` from the embedded bytes."""
    from .software_gl import CLIENT_JS

    player = f"""<script>(() => {{
  const bytes = Uint8Array.from(atob("{base64.b64encode(data).decode('ascii')}"), c => c.charCodeAt(0));
  const url = new URL(location.href);
  if (url.searchParams.get("playbackPath") !== {json.dumps(RECORDING_NAME)}) {{
    url.searchParams.set("playbackPath", {json.dumps(RECORDING_NAME)});
    history.replaceState(null, "", url.href);
  }}
  const fetch0 = window.fetch.bind(window);
  window.fetch = (u, o) => String(u && u.url || u).endsWith({json.dumps(RECORDING_NAME)})
    ? Promise.resolve(new Response(bytes, {{headers: {{"Content-Type": "application/octet-stream"}}}})) : fetch0(u, o);
}})();</script><title>{html.escape(title)}</title>"""
    page = viser_private.client_page()
    head = page.index("<head>") + len("<head>")
    return (page[:head] + player + CLIENT_JS + page[head:]).encode("utf-8")


class MotionExporter(CsvExporter):
    """The 3D recording's download: the CSV export's limits (one at a time, one per
    :data:`~app.export.MIN_INTERVAL_S` per browser address, the bytes in flight bounded), the
    recording made on its worker thread, never the sim thread's."""

    def content(self, client: Any, filename: str, job: dict, header: str) -> tuple[bytes, Progress | None]:
        motion = job["frames"]
        about = f"{len(motion)} frames, {len(motion) / FPS:.1f} s of simulated time"
        progress = Progress(client, filename, {}, what="3D recording", about=about) if client is not None else None
        data = recording(job["values"], motion, camera=job.get("camera"))
        return standalone_html(data, header or filename), progress
