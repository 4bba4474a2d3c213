"""3D scene of the whole Xu 2017 rotor: the bearing scene's machine, with the rotor moved as a
rigid body by the two bearing-plane displacements (bearings A and B move independently).

The drawing is the bearing's (:class:`~app.scene_bearing.BearingScene`: stators, coils,
sensors, backup bearings, shaft and flywheel); what differs is the pose. The simulation gives
the displacement at bearing A (world x = z_A, left) and B (z_B, right); the rigid rotor's
centre-of-mass shift c and tilt t follow from d(z) = c + t·z, both drawn × the exaggeration
(so a tilt is magnified as much as a shift, and each journal sits where its bearing's
displacement puts it; a drawn journal never passes its backup ring). Coils colour by their own
channel's current (A-x, A-y on the left, B-x, B-y on the right), each backup ring turns red
when the rotor touches it, and there is one orbit inset per bearing, above it, stating both
factors, and a side view of the axis (:class:`TiltInset`) magnified as the orbits, where the tilt
shows even when the 3D rotor's is too small to see. Only the sim thread calls :meth:`RotorScene.update`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import viser

from maglev_core.rotor.figures import rigid_pose

from . import colors, meshes, scene_render
from .orbit_inset import LABEL_SCALE, OrbitInset, facing_basis
from .geometry import MACHINE, Machine
from .scene_bearing import BearingScene

#: the orbit insets: above each bearing, facing the default camera (metres, world)
INSET_CENTRES_M = {"A": (-0.15, 0.0, 0.13), "B": (0.15, 0.0, 0.13)}
INSET_RADIUS_M = 0.04
#: the side view of the rotor's axis: below the rotor, A on the left, B on the right
TILT_CENTRE_M = (0.0, 0.0, -0.215)   # below the 105 mm flywheel (issue 24: the steel rotor's wheel)
TILT_HALF_M = 0.12
TILT_RGB = {"x": (25, 113, 194), "y": (232, 89, 12)}
#: the rotor's drawn orientation is re-sent when its axis turns by more than this (rad)
ANGLE_EPS_RAD = 2e-4


@dataclass
class RotorFrame:
    """What one published frame shows (all from the simulation; units in the names)."""

    x_a_um: float
    y_a_um: float
    x_b_um: float
    y_b_um: float
    currents_A: tuple[float, float, float, float]   # A-x, A-y, B-x, B-y
    spin_angle_rad: float
    in_contact: bool     # lately (MachineView._touching: CONTACT_SHOWN_S), not "so far"


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def orientation(tilt_world: np.ndarray, spin_rad: float) -> np.ndarray:
    """wxyz of the rotor turned by ``spin_rad`` about its own axis, whose world direction is
    (1, 0, 0) + ``tilt_world`` (the tilt as a displacement per axial metre, ⟂ to x)."""
    axis = np.array([1.0, 0.0, 0.0]) + tilt_world
    axis /= np.linalg.norm(axis)
    k = np.cross([1.0, 0.0, 0.0], axis)
    s = float(np.linalg.norm(k))
    angle = math.atan2(s, float(axis[0]))
    q_tilt = np.array([1.0, 0.0, 0.0, 0.0]) if s < 1e-15 else \
        np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * k / s])
    q_spin = np.array([math.cos(spin_rad / 2), math.sin(spin_rad / 2), 0.0, 0.0])
    return _quat_mul(q_tilt, q_spin)


class TiltInset:
    """The rotor's axis in side view, facing the camera: the displacement at A (left) and B (right)
    in the x plane (blue) and the y plane (orange), magnified as the orbit insets (red: the
    clearance). The 3D rotor can tilt only as far as its drawn backup gap allows (< 1°); here a
    tilt of 230 µrad is a slope of a quarter of the clearance band."""

    def __init__(self, server: viser.ViserServer, root: str, clearance_um: float, scale_m_per_um: float,
                 z_ends_m: tuple[float, float]):
        self.clearance_um, self.scale = float(clearance_um), float(scale_m_per_um)
        self.z_ends_m = z_ends_m
        self.right, self.up = facing_basis()
        self.centre = np.array(TILT_CENTRE_M)
        h = self.clearance_um
        lines = [[self._p(-1, -h), self._p(1, -h)], [self._p(-1, h), self._p(1, h)]]
        server.scene.add_line_segments(f"{root}/tilt_inset/clearance", np.array(lines, np.float32), (215, 50, 45),
                                       thickness=2.0, thickness_units="screen")
        ends = [[self._p(-1, 0), self._p(1, 0)], [self._p(-1, -h), self._p(-1, h)], [self._p(1, -h), self._p(1, h)]]
        server.scene.add_line_segments(f"{root}/tilt_inset/frame", np.array(ends, np.float32), (170, 170, 175),
                                       thickness=1.0, thickness_units="screen")
        self.axes = server.scene.add_line_segments(
            f"{root}/tilt_inset/axis", np.array([[self._p(-1, 0), self._p(1, 0)]] * 2, np.float32),
            np.array([[TILT_RGB["x"]] * 2, [TILT_RGB["y"]] * 2], np.uint8), thickness=3.0, thickness_units="screen")
        server.scene.add_label(f"{root}/tilt_inset/A", "A", position=tuple(self._p(-1.08, 0)), font_screen_scale=LABEL_SCALE,
                               anchor="center-right")
        server.scene.add_label(f"{root}/tilt_inset/B", "B", position=tuple(self._p(1.08, 0)), font_screen_scale=LABEL_SCALE,
                               anchor="center-left")
        self.label = server.scene.add_label(f"{root}/tilt_inset/label", self.text(0.0, 0.0),
                                            position=tuple(self._p(0, -1.25 * h)), font_screen_scale=LABEL_SCALE,
                                            anchor="top-center")
        self._last_text = self.label.text
        self.ends_um: dict[str, tuple[float, float]] = {}

    def _p(self, side: float, d_um: float) -> np.ndarray:
        return (self.centre + side * TILT_HALF_M * self.right + self.scale * d_um * self.up).astype(np.float32)

    def text(self, tilt_x_urad: float, tilt_y_urad: float) -> str:
        # three short lines: one line was wider than the 3D view at 1280×720 (its ends cut off)
        return (f"rotor axis, side view ×{self.scale * 1e6:,.0f}\n(blue: x, orange: y; red: clearance)\n"
                f"tilt x {round(tilt_x_urad):+d} µrad, y {round(tilt_y_urad):+d} µrad")   # int: no "-0"

    def update(self, d_a_um: np.ndarray, d_b_um: np.ndarray) -> None:
        """The axis lines from the displacement at A and B (µm, [x, y]); beyond the clearance they sit on it."""
        h = self.clearance_um
        a, b = np.clip(d_a_um, -h, h), np.clip(d_b_um, -h, h)
        self.ends_um = {"x": (float(a[0]), float(b[0])), "y": (float(a[1]), float(b[1]))}
        self.axes.points = np.array([[self._p(-1, a[k]), self._p(1, b[k])] for k in range(2)], np.float32)
        tilt = (np.asarray(d_b_um) - np.asarray(d_a_um)) / (self.z_ends_m[1] - self.z_ends_m[0])
        text = self.text(float(tilt[0]), float(tilt[1]))
        if text != self._last_text:
            self.label.text = text
            self._last_text = text


class RotorScene(BearingScene):
    def __init__(self, server: viser.ViserServer, values: dict, root: str = "/rotor", machine: Machine | None = None):
        self.z_bearing_m = (float(values["bearing_a_z_m"]), float(values["bearing_b_z_m"]))
        self.z_backup_m = (float(values["backup_a_z_m"]), float(values["backup_b_z_m"]))
        # the machine description with its planes where the model has them (one object for both)
        super().__init__(server, values, root, machine=(machine or MACHINE).for_values(values))
        self._last_wxyz: np.ndarray | None = None
        self._last_contacts: tuple[bool, bool] | None = None
        #: the drawn journal displacement (world metres) at bearing A and B, last frame
        self.drawn_ends_m = (np.zeros(3), np.zeros(3))

    def _add_insets(self) -> None:
        self.orbits = {end: OrbitInset(self.server, self.root, self.clearance_um, centre_m=c,
                                       radius_m=INSET_RADIUS_M, name=f"orbit_{end.lower()}",
                                       title=f"bearing {end}", label_side="left" if end == "A" else "right",
                                       explain=end == "A")
                       for end, c in INSET_CENTRES_M.items()}
        self.tilt = TiltInset(self.server, self.root, self.clearance_um, self.orbits["A"].scale_m_per_um,
                              self.z_bearing_m)

    def _world(self, x_um: float, y_um: float) -> np.ndarray:
        return (x_um * meshes.BEARING_X + y_um * meshes.BEARING_Y) * 1e-6 * self.exaggeration

    def update(self, f: RotorFrame) -> None:  # type: ignore[override]
        za, zb = self.z_bearing_m
        c, t = rigid_pose(np.array([f.x_a_um, f.y_a_um]), np.array([f.x_b_um, f.y_b_um]), za, zb)
        # drawn: each journal (at the drawn bearing planes) magnified, held at its backup ring
        ends = []
        for x in self.z_bearing_m:
            d = self._world(*(c + t * x))
            r = float(np.linalg.norm(d))
            ends.append(d * (self.g.backup_gap / r) if r > self.g.backup_gap else d)
        self.drawn_ends_m = (ends[0], ends[1])
        pos, tilt = rigid_pose(ends[0], ends[1], za, zb)
        if self._last_position is None or np.max(np.abs(pos - self._last_position)) > scene_render.POSITION_EPS_M:
            self.rotor.position = tuple(pos)          # send only what changed
            self._last_position = pos
        wxyz = orientation(tilt, f.spin_angle_rad)
        if self._last_wxyz is None or np.max(np.abs(wxyz - self._last_wxyz)) > ANGLE_EPS_RAD:
            self.rotor.wxyz = tuple(wxyz)
            self._last_wxyz = wxyz
        fs = self.current_full_scale_A
        for k, (handle, axis, sign) in enumerate(self.coils):     # left (A) four, then right (B)
            end = 0 if k < 4 else 1
            current = sign * f.currents_A[2 * end + (0 if axis == "x" else 1)]
            col = colors.current_color(scene_render.quantized(current, fs), fs)
            if self._last_colors.get(k) != col:
                handle.color = col
                self._last_colors[k] = col
        contacts = tuple(bool(np.hypot(*(c + t * z)) >= self.clearance_um) for z in self.z_backup_m)
        if f.in_contact and not any(contacts):   # in contact within this frame's samples
            contacts = (True, True)
        if contacts != self._last_contacts:
            for h, on in zip(self.backups, contacts):
                h.color = colors.BACKUP_CONTACT if on else colors.BACKUP_OK
            self._last_contacts = contacts
            self._last_contact = any(contacts)

    def update_orbits(self, window: dict) -> None:
        """The insets: the window's orbit at bearing A and at bearing B, the axis now."""
        for end, inset in self.orbits.items():
            p = end.lower()
            inset.update(window[f"x_{p}_um"], window[f"y_{p}_um"], self.exaggeration)
        self.tilt.update(*(np.array([window[f"x_{p}_um"][-1], window[f"y_{p}_um"][-1]]) for p in "ab"))


__all__ = ["RotorScene", "RotorFrame", "rigid_pose", "orientation"]
