"""The rotor orbit drawn magnified in the 3D view, and the exaggeration stated on screen.

The rotor's real motion is micrometres: at the default exaggeration a 10 µm unbalance orbit
is a few pixels. Above the flywheel, facing the default camera (x to the right, y up), a
circle of ``RADIUS_M`` stands for the backup-bearing clearance; the orbit of the last plot
window is drawn inside it at the same scale (``RADIUS_M / clearance``: 333× for 150 µm), as
a trail that fades from grey (oldest) to blue (newest), with a dot at the present position.
A scene label states both factors.

At that scale the ≈ 10 µm orbit around the bearing's ≈ 60 µm offset is 3 mm: a few pixels
on a 1280×720 projector, not readable as a trail. So beside the clearance circle a
**detail** (:class:`OrbitDetail`) draws the same trail magnified again, around the orbit's
centre, auto-scaled in 1-2-5 steps (:class:`app.plots.OrbitZoom`, the orbit chart's own
zoom): its grey circle is ±(the stated half-width) around the stated centre, its label
states its factor. When the orbit needs the whole clearance the detail shows it too (red).

Labels are drawn at :data:`LABEL_SCALE` × viser's screen font (≈ 18 px), for a projector.
"""

from __future__ import annotations

import numpy as np
import viser

from .geometry import DEFAULT_CAMERA
from .plots import OrbitZoom

RADIUS_M = 0.05            # drawn radius of the clearance circle
CENTRE_M = (0.0, 0.02, 0.18)   # above the flywheel (radius 0.105 m: the machine description, issue 24)
#: the trail: the newest TRAIL_SHARE of the window (2.5 turns at 200 Hz in the default 0.05 s)
#: in at most TRAIL_POINTS points. With software WebGL each drawn segment of a wide line costs:
#: 120 points over the whole window (10 turns drawn over each other) cost ~15 ms of a ~50 ms
#: frame for the two trails (benchmarks/bench_frame_cost.py, "no trails")
TRAIL_POINTS, TRAIL_SHARE = 48, 0.25
CIRCLE_SEGMENTS = 48    # a 130 px circle: 48 chords are within 0.2 px of it; each segment costs (see TRAIL_POINTS)
OLD = np.array([175, 180, 195], np.uint8)   # the oldest point: still visible on white, from a projector
NEW = np.array([25, 90, 220], np.uint8)
CLEARANCE_RGB = (215, 50, 45)
#: line widths in screen pixels: wide enough to read from the back of a lecture hall
TRAIL_PX, CLEARANCE_PX = 6.0, 3.5
#: scene labels at this × viser's screen font size (1.0 ≈ 11 px): ≈ 18 px, read from a projector
LABEL_SCALE = 1.6
#: the detail: to the right of the clearance circle (in the inset's plane), this half-side
DETAIL_OFFSET_M, DETAIL_RADIUS_M = 0.125, 0.05
FRAME_RGB = (150, 150, 160)


def facing_basis() -> tuple[np.ndarray, np.ndarray]:
    """(right, up): unit vectors of a plane facing the default camera, x to the right, y up."""
    eye, target = (np.asarray(p, float) for p in DEFAULT_CAMERA)
    view = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(view, (0.0, 0.0, 1.0))
    right /= np.linalg.norm(right)
    return right, np.cross(right, view)


class OrbitInset:
    def __init__(self, server: viser.ViserServer, root: str, clearance_um: float,
                 centre_m: tuple[float, float, float] = CENTRE_M, radius_m: float = RADIUS_M,
                 name: str = "orbit_inset", title: str = "orbit x–y", detail: bool = False,
                 label_side: str = "center", explain: bool = True):
        self.server, self.root, self.title = server, root, title
        #: the label's second and third lines (clearance, drawn motion); False: the title line only
        #: (the rotor's bearing-B inset: bearing A's label says them for both, and at 1280×720 the two
        #: three-line labels overlapped)
        self.explain = explain
        self.centre = np.array(centre_m)
        self.radius_m = float(radius_m)
        self.right, self.up = facing_basis()          # the inset's x and y axes, facing the camera
        self.clearance_um = float(clearance_um)
        self.scale_m_per_um = self.radius_m / self.clearance_um
        a = np.linspace(0.0, 2 * np.pi, CIRCLE_SEGMENTS + 1)
        ring = self._to_world(self.clearance_um * np.cos(a), self.clearance_um * np.sin(a))
        server.scene.add_line_segments(f"{root}/{name}/clearance", _closed(ring),
                                       CLEARANCE_RGB, thickness=CLEARANCE_PX, thickness_units="screen")
        cross = np.array([[self._to_world(-self.clearance_um, 0)[0], self._to_world(self.clearance_um, 0)[0]],
                          [self._to_world(0, -self.clearance_um)[0], self._to_world(0, self.clearance_um)[0]]])
        server.scene.add_line_segments(f"{root}/{name}/axes", cross, (170, 170, 175), thickness=1.0,
                                       thickness_units="screen")
        self.trail = server.scene.add_line_segments(
            f"{root}/{name}/trail", np.zeros((1, 2, 3), np.float32), NEW, thickness=TRAIL_PX,
            thickness_units="screen")
        self.dot = server.scene.add_icosphere(f"{root}/{name}/now", radius=0.006, color=(10, 40, 160),
                                              position=tuple(self.centre))
        # above the circle; "left" / "right": starting / ending at the circle's edge (an inset
        # near the view's edge keeps its label in view)
        shift = {"left": -1.0, "center": 0.0, "right": 1.0}[label_side] * self.radius_m * self.right
        self.label = server.scene.add_label(f"{root}/{name}/label", self.text(1.0),
                                            position=tuple(self.centre + (self.radius_m + 0.004) * self.up + shift),
                                            font_screen_scale=LABEL_SCALE, anchor=f"bottom-{label_side}")
        self._last_text = self.label.text
        self.detail = OrbitDetail(server, f"{root}/{name}/detail", self.centre + DETAIL_OFFSET_M * self.right,
                                  self.right, self.up, self.clearance_um) if detail else None

    def _to_world(self, x_um, y_um) -> np.ndarray:
        return _plane(self.centre, self.right, self.up, self.scale_m_per_um, x_um, y_um)

    def text(self, exaggeration: float) -> str:
        head = f"{self.title} ×{self.scale_m_per_um * 1e6:,.0f}"
        if not self.explain:
            return head
        return f"{head}\n(red: clearance {self.clearance_um:g} µm)\nrotor motion drawn ×{exaggeration:,.0f}"

    def update(self, x_um: np.ndarray, y_um: np.ndarray, exaggeration: float) -> None:
        """The trail of the window's newest part (sim thread); points beyond the clearance sit on
        the circle. The detail's scale follows the whole window."""
        if len(x_um) >= 2:
            n = len(x_um)
            tail = max(2, int(n * TRAIL_SHARE))
            pick = np.unique(np.linspace(n - tail, n - 1, min(tail, TRAIL_POINTS)).astype(int))
            x, y = np.asarray(x_um, float)[pick], np.asarray(y_um, float)[pick]
            r = np.hypot(x, y)
            k = np.where(r > self.clearance_um, self.clearance_um / np.maximum(r, 1e-12), 1.0)
            p = self._to_world(x * k, y * k)
            self.trail.points, self.trail.colors = _trail(p)
            self.dot.position = tuple(p[-1])
            if self.detail is not None:
                self.detail.update(np.asarray(x_um, float), np.asarray(y_um, float), x, y)
        text = self.text(exaggeration)
        if text != self._last_text:
            self.label.text = text
            self._last_text = text


def _plane(centre: np.ndarray, right: np.ndarray, up: np.ndarray, m_per_um: float, x_um, y_um) -> np.ndarray:
    """World points (float32) of (x, y) µm in a plane through ``centre`` spanned by ``right``, ``up``."""
    x_um, y_um = np.atleast_1d(x_um), np.atleast_1d(y_um)
    return (centre + m_per_um * (np.outer(x_um, right) + np.outer(y_um, up))).astype(np.float32)


def _closed(ring: np.ndarray) -> np.ndarray:
    """Segments (N, 2, 3) joining consecutive points of ``ring``."""
    return np.stack([ring[:-1], ring[1:]], axis=1)


def _trail(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Segments of the polyline ``p`` and their colours, fading from OLD to NEW."""
    w = np.linspace(0.0, 1.0, len(p) - 1)[:, None]
    c = (OLD * (1 - w) + NEW * w).astype(np.uint8)
    return _closed(p), np.stack([c, c], axis=1)


class OrbitDetail:
    """The orbit's trail magnified again around its own centre (see the module docstring):
    a grey square of half-side ``DETAIL_RADIUS_M`` stands for ±``zoom.limit_um`` around
    ``zoom.center_um`` (the zoom's view, as in the orbit chart); the label states the factor
    and the centre. Scale changes (1-2-5
    steps, hysteresis) are the only times its frame and label are re-sent."""

    def __init__(self, server: viser.ViserServer, path: str, centre: np.ndarray, right: np.ndarray,
                 up: np.ndarray, clearance_um: float, radius_m: float = DETAIL_RADIUS_M):
        self.centre, self.right, self.up, self.radius_m = np.asarray(centre, float), right, up, float(radius_m)
        self.clearance_um = float(clearance_um)
        self.zoom = OrbitZoom(1.2 * self.clearance_um)
        a = np.linspace(0.0, 2 * np.pi, CIRCLE_SEGMENTS + 1)
        self._unit = np.stack([np.cos(a), np.sin(a)], axis=1)
        corners = _plane(self.centre, self.right, self.up, self.radius_m, [-1, 1, 1, -1, -1], [-1, -1, 1, 1, -1])
        self.frame = server.scene.add_line_segments(f"{path}/frame", _closed(corners), FRAME_RGB,
                                                    thickness=2.0, thickness_units="screen")
        self.clearance = server.scene.add_line_segments(f"{path}/clearance", self._circle(self.radius_m / 1.2),
                                                        CLEARANCE_RGB, thickness=CLEARANCE_PX,
                                                        thickness_units="screen", visible=False)
        self.trail = server.scene.add_line_segments(f"{path}/trail", np.zeros((1, 2, 3), np.float32), NEW,
                                                    thickness=TRAIL_PX, thickness_units="screen")
        self.label = server.scene.add_label(f"{path}/label", self.text(),      # below: the inset's is above
                                            position=tuple(self.centre - (self.radius_m + 0.004) * self.up),
                                            font_screen_scale=LABEL_SCALE, anchor="top-center")
        self._key = (self.zoom.limit_um, self.zoom.center_um)

    def _circle(self, r_m: float) -> np.ndarray:
        return _closed(_plane(self.centre, self.right, self.up, 1.0, r_m * self._unit[:, 0], r_m * self._unit[:, 1]))

    @property
    def scale_m_per_um(self) -> float:
        return self.radius_m / self.zoom.limit_um

    def text(self) -> str:
        cx, cy = self.zoom.center_um
        if self.zoom.limit_um >= self.zoom.full_um:
            return f"detail ×{self.scale_m_per_um * 1e6:,.0f}\nthe whole clearance"
        return (f"detail ×{self.scale_m_per_um * 1e6:,.0f}\n±{self.zoom.limit_um:g} µm around\n"
                f"x {cx:g}, y {cy:g} µm")

    def update(self, x_um: np.ndarray, y_um: np.ndarray, trail_x_um: np.ndarray, trail_y_um: np.ndarray) -> None:
        """The view for the window's orbit (``x_um``, ``y_um``); the trail drawn in it."""
        self.zoom.fit(x_um, y_um)
        key = (self.zoom.limit_um, self.zoom.center_um)
        if key != self._key:     # a new scale: its label (and whether the clearance is in view)
            self._key = key
            self.label.text = self.text()
            self.clearance.visible = self.zoom.limit_um >= self.zoom.full_um
        cx, cy = self.zoom.center_um
        lim = self.zoom.limit_um
        p = _plane(self.centre, self.right, self.up, self.scale_m_per_um,
                   np.clip(trail_x_um - cx, -lim, lim), np.clip(trail_y_um - cy, -lim, lim))
        self.trail.points, self.trail.colors = _trail(p)
