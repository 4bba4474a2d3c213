"""The rotor orbit drawn magnified in the 3D view, and the exaggeration stated on screen.

The rotor's real motion is micrometres: at the default exaggeration a 10 µm unbalance orbit
is a few pixels. Above the flywheel, facing the default camera (x to the right, y up), a
circle of ``RADIUS_M`` stands for the backup-bearing clearance; the orbit of the last plot
window is drawn inside it at the same scale (``RADIUS_M / clearance``: 400× for 150 µm), as
a trail that fades from grey (oldest) to blue (newest), with a dot at the present position. A 150 µm clearance and a 10 µm orbit (1/15 of the circle) are then both
visible from the default camera. A scene label states both factors.
"""

from __future__ import annotations

import numpy as np
import viser

from .geometry import DEFAULT_CAMERA

RADIUS_M = 0.05            # drawn radius of the clearance circle
CENTRE_M = (0.0, 0.02, 0.16)   # above the flywheel (radius 0.085 m)
TRAIL_POINTS = 120         # the trail: at most this many points of the window
CIRCLE_SEGMENTS = 96
OLD = np.array([175, 180, 195], np.uint8)   # the oldest point: still visible on white, from a projector
NEW = np.array([25, 90, 220], np.uint8)
CLEARANCE_RGB = (215, 50, 45)
#: line widths in screen pixels: wide enough to read from the back of a lecture hall
TRAIL_PX, CLEARANCE_PX = 6.0, 3.5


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
                 name: str = "orbit_inset", title: str = "orbit x–y"):
        self.server, self.root, self.title = server, root, title
        self.centre = np.array(centre_m)
        self.radius_m = float(radius_m)
        self.right, self.up = facing_basis()          # the inset's x and y axes, facing the camera
        self.clearance_um = float(clearance_um)
        self.scale_m_per_um = self.radius_m / self.clearance_um
        a = np.linspace(0.0, 2 * np.pi, CIRCLE_SEGMENTS + 1)
        ring = self._to_world(self.clearance_um * np.cos(a), self.clearance_um * np.sin(a))
        server.scene.add_line_segments(f"{root}/{name}/clearance", np.stack([ring[:-1], ring[1:]], axis=1),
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
        self.label = server.scene.add_label(f"{root}/{name}/label", self.text(1.0),
                                            position=tuple(self.centre + (self.radius_m + 0.004) * self.up),
                                            font_screen_scale=1.0, anchor="bottom-center")
        self._last_text = self.label.text

    def _to_world(self, x_um, y_um) -> np.ndarray:
        x_um, y_um = np.atleast_1d(x_um), np.atleast_1d(y_um)
        return (self.centre + self.scale_m_per_um * (np.outer(x_um, self.right)
                                                     + np.outer(y_um, self.up))).astype(np.float32)

    def text(self, exaggeration: float) -> str:
        return (f"{self.title} ×{self.scale_m_per_um * 1e6:,.0f} (red: clearance {self.clearance_um:g} µm)\n"
                f"rotor motion drawn ×{exaggeration:,.0f}")

    def update(self, x_um: np.ndarray, y_um: np.ndarray, exaggeration: float) -> None:
        """The trail of the window (sim thread). Points beyond the clearance sit on the circle."""
        if len(x_um) >= 2:
            step = max(1, len(x_um) // TRAIL_POINTS)
            x, y = np.asarray(x_um[::step], float), np.asarray(y_um[::step], float)
            r = np.hypot(x, y)
            k = np.where(r > self.clearance_um, self.clearance_um / np.maximum(r, 1e-12), 1.0)
            p = self._to_world(x * k, y * k)
            n = len(p) - 1
            w = np.linspace(0.0, 1.0, n)[:, None]
            c = (OLD * (1 - w) + NEW * w).astype(np.uint8)
            self.trail.points = np.stack([p[:-1], p[1:]], axis=1)
            self.trail.colors = np.stack([c, c], axis=1)
            self.dot.position = tuple(p[-1])
        text = self.text(exaggeration)
        if text != self._last_text:
            self.label.text = text
            self._last_text = text
