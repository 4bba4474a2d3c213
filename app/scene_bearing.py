"""3D scene of the Xu 2017 bearing: two radial bearings carrying one CMG rotor.

Each bearing: stator ring with four poles and their coils (+X, +Y, -X, -Y), a
permanent-magnet bias ring, two displacement sensors (X and Y) and a backup bearing.
What is drawn where is the machine description ``maglev_core.rotor.geometry.XU2017`` (the
parts and planes the model's inertias and planes are computed from); ``app/geometry.py`` adds
the stator's visual sizes. The rotor (shaft, laminations, sensor targets, backup sleeves,
flywheel with a marker) is one scene frame that the sim
thread moves with the simulated x/y (times an exaggeration factor) and spins at a
slowed rate. Coil colours follow the coil current; the backup bearings turn red on
touchdown. Only the sim thread calls :meth:`BearingScene.update`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import viser

from . import colors, meshes, scene_render
from .geometry import BEARING, MACHINE, BearingGeometry, Machine
from .orbit_inset import OrbitInset

STATOR_OPACITY = 0.3

#: Poles in the order +X, +Y, -X, -Y: (angle in the bearing plane, axis, sign of its current)
POLES = ((0.0, "x", +1.0), (math.pi / 2, "y", +1.0), (math.pi, "x", -1.0), (-math.pi / 2, "y", -1.0))


@dataclass
class BearingFrame:
    """What one published frame shows (all from the simulation; units in the names)."""

    x_um: float
    y_um: float
    ix_A: float
    iy_A: float
    spin_angle_rad: float
    in_contact: bool     # lately (MachineView._touching: CONTACT_SHOWN_S), not "so far"


class BearingScene:
    def __init__(self, server: viser.ViserServer, values: dict, root: str = "/bearing",
                 geom: BearingGeometry = BEARING, machine: Machine = MACHINE):
        self.server, self.root, self.g, self.machine = server, root, geom, machine
        self.clearance_um = float(values["clearance_um"])
        self.current_full_scale_A = 0.25 * float(values["current_limit_A"])
        #: displacement gain that makes a real touchdown touch the drawn backup bearing
        self.default_exaggeration = geom.backup_gap / (self.clearance_um * 1e-6)
        self.exaggeration = self.default_exaggeration
        self.coils: list[tuple[viser.MeshHandle, str, float]] = []
        self.backups: list[viser.MeshHandle] = []
        self.mesh_names: list[str] = []
        self._build()
        self._last_colors: dict[int, tuple] = {}
        self._last_contact: bool | None = None
        self._last_position: np.ndarray | None = None
        self._last_angle: float | None = None

    # -- construction -----------------------------------------------------------------
    def _add(self, name: str, mesh: meshes.Mesh, color, **kw) -> viser.MeshHandle:
        return scene_render.add_mesh(self.server, self.mesh_names, f"{self.root}/{name}", mesh, color, **kw)

    def _build(self) -> None:
        g, mc = self.g, self.machine
        com = mc.com_z_m                           # world x = the model's z (from the centre of mass)
        self.frame = self.server.scene.add_frame(self.root, show_axes=False)
        za, zs, zk = (mc.planes[k] for k in ("bearing", "sensor", "backup"))
        for j, (side, sx) in enumerate((("left", -1.0), ("right", 1.0))):
            end = "AB"[j]
            lam, target, sleeve = (mc.part(f"{n}_{end}") for n in ("lamination", "target", "sleeve"))
            r_face = lam.r_out_m + g.air_gap
            x0 = za[j] - com
            # translucent stator and bias ring: the coils inside and their current colour show
            self._add(f"{side}/stator", meshes.ring(g.stator_inner, g.stator_outer, g.stator_width, x0),
                      colors.STEEL, opacity=STATOR_OPACITY)
            self._add(f"{side}/pm_ring", meshes.ring(g.pm_inner, g.pm_outer, g.pm_width,
                                                     x0 + sx * 0.5 * (g.stator_width + g.pm_width)),
                      colors.MAGNET, opacity=STATOR_OPACITY + 0.2)
            poles = [meshes.radial_box(th, r_face, g.stator_inner + 0.001, g.pole_width, g.stator_width, x0)
                     for th, _, _ in POLES]
            self._add(f"{side}/poles", meshes.merge(poles), colors.DARK_STEEL)
            for k, (th, axis, sign) in enumerate(POLES):
                coil = meshes.radial_box(th, r_face + 0.0015, g.stator_inner, g.pole_width + 2 * g.coil_depth,
                                         g.stator_width - 0.004, x0)
                label = ("+" if sign > 0 else "-") + axis.upper()
                handle = self._add(f"{side}/coil_{label}", coil, colors.COPPER_IDLE)
                self.coils.append((handle, axis, sign))
            xs = zs[j] - com
            r_probe = target.r_out_m + g.sensor_gap
            for th, axis in ((0.0, "x"), (math.pi / 2, "y")):
                rod = meshes.radial_rod(th, r_probe, r_probe + g.sensor_length, g.sensor_radius, xs)
                self._add(f"{side}/sensor_{axis}", rod, colors.SENSOR)
            xb = zk[j] - com
            self.backups.append(self._add(f"{side}/backup_bearing",
                                          meshes.ring(sleeve.r_out_m + g.backup_gap, g.backup_outer,
                                                      g.backup_width, xb), colors.BACKUP_OK))
        # the rotor: every part of the machine description under one frame, moved and spun as a rigid body
        self.rotor = self.server.scene.add_frame(f"{self.root}/rotor", show_axes=False)
        parts = mc.parts()
        solid = lambda p: (meshes.ring(p.r_in_m, p.r_out_m, p.length_m, p.z_m - com) if p.r_in_m > 0 else
                           meshes.disc(p.r_out_m, p.length_m, p.z_m - com, sections=48))
        self._add("rotor/shaft", solid(mc.part("shaft")), colors.ROTOR)
        self._add("rotor/wheel", meshes.merge([solid(mc.part(n)) for n in ("rim", "web", "hub")]), colors.ROTOR)
        self._add("rotor/journals", meshes.merge([solid(p) for p in parts
                                                  if p.name.split("_")[0] in ("lamination", "target", "sleeve")]),
                  colors.DARK_STEEL)
        rim = mc.part("rim")
        self._add("rotor/marker", meshes.radial_box(0.0, rim.r_in_m, rim.r_out_m + 0.001,
                                                    0.012, rim.length_m + 0.002, rim.z_m - com), colors.MARKER)
        self._add_insets()

    def _add_insets(self) -> None:
        """The orbit magnified above the flywheel, facing the camera, with the exaggeration stated."""
        self.orbit = OrbitInset(self.server, self.root, self.clearance_um, detail=True)

    # -- per frame (sim thread only) ------------------------------------------------------
    def update(self, f: BearingFrame) -> None:
        d = (f.x_um * meshes.BEARING_X + f.y_um * meshes.BEARING_Y) * 1e-6 * self.exaggeration
        r = float(np.linalg.norm(d))
        if r > self.g.backup_gap:          # drawn contact: the journal rests on the backup ring
            d *= self.g.backup_gap / r
        if self._last_position is None or np.max(np.abs(d - self._last_position)) > scene_render.POSITION_EPS_M:
            self.rotor.position = tuple(d)     # send only what changed
            self._last_position = d
        if f.spin_angle_rad != self._last_angle:
            half = 0.5 * f.spin_angle_rad
            self.rotor.wxyz = (math.cos(half), math.sin(half), 0.0, 0.0)
            self._last_angle = f.spin_angle_rad
        for k, (handle, axis, sign) in enumerate(self.coils):
            current = sign * (f.ix_A if axis == "x" else f.iy_A)
            fs = self.current_full_scale_A
            c = colors.current_color(scene_render.quantized(current, fs), fs)
            if self._last_colors.get(k) != c:   # send only what changed
                handle.color = c
                self._last_colors[k] = c
        contact = f.in_contact or math.hypot(f.x_um, f.y_um) >= self.clearance_um
        if contact != self._last_contact:
            for h in self.backups:
                h.color = colors.BACKUP_CONTACT if contact else colors.BACKUP_OK
            self._last_contact = contact

    def set_visible(self, visible: bool) -> None:
        self.frame.visible = visible
