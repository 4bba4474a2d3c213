"""Each tab's own look back at the last minute (issue 27): a *timeline (this tab)* folder with
pause, a slider over the held span, "jump to the last touchdown", replay at 0.01–1× and "live
again", and, at the moment looked at, the sim time, every channel's value and two charts of the
plot window ending there. The run goes on meanwhile, and every other tab stays live: the handles
are the tab's own (``client.gui``), the recording is the machine's :class:`app.timeline.Timeline`.

The design rules hold: a callback only sets a flag on the tab's :class:`TabRequest` (under its
lock); the sim thread, at its frames (:meth:`TabTimelines.update`, from ``Dashboard.render``),
creates a new tab's handles, applies the flags and writes every handle. Every value a tab sends
is checked like the shared inputs' (a :class:`~app.validation.ClientValueGuard` on the tab's
own GUI). Values at a moment come from the timeline: the sample itself within the newest 5 s
(full rate), the envelope bin's middle beyond (1 ms bins: "envelope" is said beside it).
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import viser
import viser.uplot

from .motion_export import MACHINES as MOTION_MACHINES
from .motion_export import SPAN_S as MOTION_SPAN_S
from .timeline import KINDS, SPAN_S

REPLAY_SPEEDS = {"0.01×": 0.01, "0.1×": 0.1, "0.25×": 0.25, "0.5×": 0.5, "1×": 1.0}
#: the charts: (title, ((channel, label, colour), …)) per machine; the first channel is the one
#: the readout leads with
CHARTS = {
    "bearing": (("coil current [A]", (("ix_A", "i_x [A]", "#1971c2"), ("iy_A", "i_y [A]", "#e8590c"))),
                ("displacement [µm]", (("x_um", "x [µm]", "#1971c2"), ("y_um", "y [µm]", "#e8590c")))),
    "rotor": (("coil current, bearing A [A]", (("i_ax_A", "i_ax [A]", "#1971c2"), ("i_ay_A", "i_ay [A]", "#e8590c"))),
              ("displacement, bearing A [µm]", (("x_a_um", "x_a [µm]", "#1971c2"), ("y_a_um", "y_a [µm]", "#e8590c")))),
    "table": (("coil currents [A]", (("i1_A", "i1 [A]", "#1971c2"), ("i2_A", "i2 [A]", "#e8590c"))),
              ("heave [µm]", (("z_um", "z [µm]", "#1971c2"),))),
}
WINDOW_S = 0.2          # the charts' window, ending at the moment shown
MARKS_SHOWN = 8


@dataclass
class TabRequest:
    """What a tab's callbacks asked for since the last frame (set under ``lock``)."""

    lock: threading.Lock = field(default_factory=threading.Lock)
    pause: bool = False
    live: bool = False
    jump: str | None = None            # a mark kind: "touchdown"
    offset_s: float | None = None      # the slider: seconds before the anchor (≤ 0)
    replay: bool = False
    rate: float = 0.1
    motion: bool = False               # download the 3D motion up to the moment shown
    png: bool = False                  # download the charts of the moment shown

    def take(self) -> dict:
        with self.lock:
            out = {"pause": self.pause, "live": self.live, "jump": self.jump, "offset_s": self.offset_s,
                   "replay": self.replay, "rate": self.rate, "motion": self.motion, "png": self.png}
            self.pause = self.live = self.replay = self.motion = self.png = False
            self.jump = self.offset_s = None
        return out

    def set(self, **kw: Any) -> None:
        with self.lock:
            for k, v in kw.items():
                setattr(self, k, v)


class TabTimeline:
    """One tab's timeline folder and its state (the sim thread's: ``t_view`` None = live)."""

    def __init__(self, client: Any, system: str, on_motion: Any = None, on_png: Any = None):
        self.client, self.system = client, system
        #: ``on_motion(client, t_end_s)``: start the 3D recording's download (the dashboard's);
        #: ``on_png(client, system, t_s)``: the charts' PNG of that moment
        self.on_motion, self.on_png = on_motion, on_png
        self.req = TabRequest()
        self.t_view: float | None = None        # the moment shown (None: live)
        self.anchor: float | None = None        # the newest time when paused (the slider's 0)
        self.play: tuple[float, float, float] | None = None   # (t at start, wall at start, rate)
        self._muted = [False]
        gui = client.gui
        self.folder = gui.add_folder("timeline (this tab)", expand_by_default=False)
        with self.folder:
            self.status = gui.add_markdown("**live** — pause to look back over the last minute (this tab only)")
            self.pause_b = gui.add_button("pause here (look back)",
                                          hint="Freeze this tab's timeline at the present; the run and other tabs go on.")
            self.live_b = gui.add_button("live again", hint="Back to the present.")
            self.jump_b = gui.add_button("jump to the last touchdown")
            self.slider = gui.add_slider("moment: seconds before the pause", -SPAN_S, 0.0, 0.001, 0.0,
                                         hint="Drag to a moment of the held minute (full rate in the newest "
                                              "5 s, 1 ms min/max envelopes before).")
            self.rate_dd = gui.add_dropdown("replay speed", tuple(REPLAY_SPEEDS), initial_value="0.1×")
            self.replay_b = gui.add_button("replay from the moment shown")
            self.readout = gui.add_markdown("")
            recordable = system in MOTION_MACHINES
            self.motion_b = gui.add_button(
                "download the 3D motion (HTML)" if recordable else "3D motion: bearing only for now",
                disabled=not recordable,
                hint=f"The {MOTION_SPAN_S:g} s of 3D motion up to the moment shown, as one HTML file that "
                     "plays in a browser with no server (viser's player: play, pause, scrub, speed).")
            self.charts = [self._chart(gui, title, series) for title, series in CHARTS.get(system, ())]
            self.png_b = gui.add_button("download these charts (PNG)",
                                        hint="The two charts above, of the moment shown (the present when live), as one PNG.")
            self.marks_md = gui.add_markdown("")
        self.pause_b.on_click(lambda _: self.req.set(pause=True))
        self.live_b.on_click(lambda _: self.req.set(live=True))
        self.jump_b.on_click(lambda _: self.req.set(jump="touchdown"))
        self.replay_b.on_click(lambda _: self.req.set(replay=True))
        self.motion_b.on_click(lambda _: self.req.set(motion=True))
        self.png_b.on_click(lambda _: self.req.set(png=True))
        self.slider.on_update(lambda _: None if self._muted[0] else self.req.set(offset_s=float(self.slider.value)))
        self.rate_dd.on_update(lambda _: self.req.set(rate=REPLAY_SPEEDS.get(self.rate_dd.value, 0.1)))
        self._shown: tuple | None = None
        self.moment: dict | None = None          # the channels at t_view (timeline.at)
        self._ghost: Any = None                  # the tab's 3D mark of the moment
        self._ghost_at: tuple | None = None

    @staticmethod
    def _chart(gui: Any, title: str, series: tuple) -> tuple:
        empty = np.zeros(2)
        handle = gui.add_uplot(
            data=(np.array([-WINDOW_S, 0.0]), *[empty] * len(series)),
            series=(viser.uplot.Series(label="t − moment [s]"),
                    *[viser.uplot.Series(label=label, stroke=colour, width=1.5) for _, label, colour in series]),
            title=title, scales={"x": viser.uplot.Scale(time=False, range=(-WINDOW_S, 0.0)),
                                 "y": viser.uplot.Scale(auto=True)},
            legend=viser.uplot.Legend(show=True), aspect=2.2)
        return handle, tuple(k for k, _, _ in series)

    # -- the sim thread ---------------------------------------------------------------------
    def update(self, timeline: Any, now_wall: float | None = None) -> None:
        """Apply the tab's requests and write its handles (sim thread, inside ``server.atomic()``)."""
        if timeline is None:
            return
        span = timeline.span()
        if span is None:
            return
        lo, hi = span
        r = self.req.take()
        now_wall = time.monotonic() if now_wall is None else now_wall
        if r["live"]:
            self.t_view = self.anchor = self.play = None
        if r["pause"] and self.t_view is None:
            self.anchor = self.t_view = hi
            self.play = None
        if r["jump"] is not None:
            m = timeline.last_mark(r["jump"])
            if m is not None:
                if self.anchor is None or m.t_s > self.anchor:     # after the pause: the slider's 0 moves on
                    self.anchor = hi
                self.t_view, self.play = m.t_s, None
        if r["offset_s"] is not None:
            if self.anchor is None:
                self.anchor = hi
            self.t_view, self.play = self.anchor + min(0.0, r["offset_s"]), None
        if r["replay"] and self.t_view is not None:
            self.play = (self.t_view, now_wall, float(r["rate"]))
        elif self.play is not None and r["rate"] != self.play[2]:
            self.play = (self._played(now_wall), now_wall, float(r["rate"]))   # a new speed from here
        if r["motion"] and self.on_motion is not None and self.system in MOTION_MACHINES:
            self.on_motion(self.client, hi if self.t_view is None else self.t_view)
        if r["png"] and self.on_png is not None:
            self.on_png(self.client, self.system, hi if self.t_view is None else self.t_view)
        if self.play is not None:
            self.t_view = self._played(now_wall)
            if self.t_view >= hi:                 # caught up with the present: live again
                self.t_view = self.anchor = self.play = None
        if self.t_view is not None:
            self.t_view = min(max(self.t_view, lo), hi)
        self._write(timeline, lo, hi)

    def _played(self, now_wall: float) -> float:
        t0, w0, rate = self.play
        return t0 + rate * (now_wall - w0)

    def _write(self, timeline: Any, lo: float, hi: float) -> None:
        if self.t_view is None:
            key = ("live",)
            if key != self._shown:
                self.status.content = "**live** — pause to look back over the last minute (this tab only)"
                self.readout.content = ""
                self._set_slider(0.0)
            self._shown = key
            return
        t = self.t_view
        key = (t, self.play is not None)          # a paused moment is written once: values as recorded
        if key == self._shown:
            return
        self._shown = key
        v = timeline.at(t)
        self.moment = v
        where = "full rate" if v.get("exact") else f"envelope, {timeline.plan.decimation * timeline.dt_s * 1e3:g} ms bins"
        mode = (f"**replay {self.play[2]:g}×**" if self.play is not None else "**paused**")
        self.status.content = (f"{mode} — this tab shows t = {t:.5f} s ({where}); held {lo:.2f} … {hi:.2f} s; "
                               "the run goes on")
        names = [k for _, series in CHARTS.get(self.system, ()) for k, _, _ in series]
        parts = [f"t = {v.get('t_s', t):.5f} s"] + [f"{k} = {v[k]:.6g}" for k in names if k in v]
        self.readout.content = "at this moment: " + " · ".join(parts)
        w, _ = timeline.window(t, WINDOW_S)
        if len(w.get("t_s", ())):
            x = np.asarray(w["t_s"]) - t
            for handle, keys in self.charts:
                handle.data = (x, *[np.asarray(w[k]) if k in w else np.zeros_like(x) for k in keys])
        marks = timeline.marks_between(lo, hi)[-MARKS_SHOWN:]
        self.marks_md.content = ("marks: " + " · ".join(f"{m.t_s:.3f} s {KINDS[m.kind]}" +
                                                       (f" ({m.text})" if m.kind in ("action", "set", "switch_on") else "")
                                                       for m in marks)) if marks else "marks: none held"
        if self.anchor is not None:
            self._set_slider(max(-SPAN_S, min(0.0, t - self.anchor)))

    def ghost(self, scene: Any, t: float | None, values: dict | None) -> None:
        """The tab's own 3D mark of the moment (bearing: a translucent orange rotor where the
        rotor was, drawn with the scene's exaggeration and contact clamp; none when live). Only
        this tab's scene gets it (``client.scene``); the shared rotor goes on moving."""
        from . import meshes

        if t is None or values is None or "x_um" not in values:
            if self._ghost is not None:
                self._ghost.remove()
                self._ghost = self._ghost_at = None
            return
        if self.system != "bearing" or getattr(scene, "machine", None) is None:
            return
        g, mc = scene.g, scene.machine       # the drawn rotor is the machine description's
        if self._ghost is None:
            com = mc.com_z_m
            shaft, rim = mc.part("shaft"), mc.part("rim")
            mesh = meshes.merge([meshes.disc(shaft.r_out_m * 1.02, shaft.length_m * 1.01, shaft.z_m - com, sections=32),
                                 meshes.ring(rim.r_in_m, rim.r_out_m * 1.02, rim.length_m * 1.02, rim.z_m - com)])
            self._ghost = self.client.scene.add_mesh_simple(
                f"{scene.root}/timeline_moment", np.asarray(mesh.vertices, np.float32),
                np.asarray(mesh.faces, np.uint32), color=(245, 130, 20), opacity=0.45, flat_shading=True)
        d = (values["x_um"] * meshes.BEARING_X + values["y_um"] * meshes.BEARING_Y) * 1e-6 * scene.exaggeration
        r = float(np.linalg.norm(d))
        if r > g.backup_gap:
            d *= g.backup_gap / r
        pos = tuple(float(c) for c in d)
        if pos != self._ghost_at:               # send only what changed
            self._ghost.position = self._ghost_at = pos

    def _set_slider(self, offset: float) -> None:
        if abs(float(self.slider.value) - offset) < 5e-4:
            return
        self._muted[0] = True
        try:
            self.slider.value = round(offset, 3)
        finally:
            self._muted[0] = False


class TabTimelines:
    """Every connected tab's :class:`TabTimeline`: connections and disconnections only queue
    (viser's thread); the sim thread builds and drops the tabs' folders at its frames."""

    def __init__(self, server: Any, guard_factory: Any = None, on_motion: Any = None, on_png: Any = None):
        self.server, self.guard_factory, self.on_motion, self.on_png = server, guard_factory, on_motion, on_png
        self._lock = threading.Lock()
        self._joined: list[Any] = []
        self._left: set[int] = set()
        self.tabs: dict[int, TabTimeline] = {}
        #: one value guard per tab's GUI, made once (a second would take over viser's handler
        #: that the first already replaced: the folder is rebuilt when the machine is switched)
        self.guards: dict[int, Any] = {}
        server.on_client_connect(self._connect)
        server.on_client_disconnect(lambda c: self._queue_leave(c.client_id))

    def _connect(self, client: Any) -> None:
        with self._lock:
            self._joined.append(client)

    def _queue_leave(self, cid: int) -> None:
        with self._lock:
            self._left.add(cid)

    def update(self, system: str, timeline: Any, scene: Any = None) -> None:
        """Sim thread, every frame (inside ``server.atomic()``); ``scene``: the machine's shared
        scene (its geometry and exaggeration, for the tab's 3D mark of the moment)."""
        with self._lock:
            joined, self._joined = self._joined, []
            left, self._left = self._left, set()
        for cid in left:
            self.tabs.pop(cid, None)
            self.guards.pop(cid, None)
        for client in joined:
            if client.client_id not in left:
                if self.guard_factory is not None and client.client_id not in self.guards:
                    self.guards[client.client_id] = self.guard_factory(client.gui)
                self.tabs[client.client_id] = TabTimeline(client, system, self.on_motion, self.on_png)
        now = time.monotonic()
        for cid, tab in list(self.tabs.items()):
            if tab.system != system:            # the machine was switched: its own charts, live
                tab.ghost(scene, None, None)
                tab.folder.remove()
                tab = self.tabs[cid] = TabTimeline(tab.client, system, self.on_motion, self.on_png)
            tab.update(timeline, now)
            if scene is not None:
                tab.ghost(scene, tab.t_view, getattr(tab, "moment", None) if tab.t_view is not None else None)
