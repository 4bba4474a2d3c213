"""3D scene of the Hu 2009 table: fixed rails, and the table hanging from 4 differential pairs.

At each corner (±a, ±b from the preset) a pair straddles the rail flange: the upper magnet
under the flange pulls the table up, the lower one on a bracket above the flange pulls it
down. Guide magnets sit beside the rails. The table (with its magnets) is one frame that the
sim thread moves in heave z and tilts by roll α and pitch β, exaggerated; the upper magnets'
colours follow each pair's control current; a red arrow shows a push.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import viser

from . import colors, meshes, scene_render
from .geometry import TABLE, TableGeometry
from .orbit_inset import LABEL_SCALE


@dataclass
class TableFrame:
    z_um: float
    roll_mrad: float
    pitch_mrad: float
    currents_A: tuple[float, float, float, float]
    in_contact: bool     # lately (MachineView._touching: CONTACT_SHOWN_S), not "so far"
    pushing: bool


#: roll and pitch are drawn this much more magnified than the heave (app/scene_table.py)
TILT_EXTRA = 250.0
#: the tilt factors tried, largest first, when the full one would take a corner past the drawn gap
_STEPS = tuple(m * 10.0 ** k for k in range(6, -1, -1) for m in (5.0, 2.0, 1.0))


def tilt_factor(full: float, tilt_m: float, limit_m: float, shown: float | None = None) -> float:
    """The factor roll and pitch are drawn with: ``full`` while the largest corner excursion it
    gives (``tilt_m`` × factor, metres at the table's edge) stays inside ``limit_m``, else the
    largest 1-2-5 step that keeps it inside. A factor is only raised again once the next one fits
    with a 20 % margin (``shown``: the factor in use), so the label does not flicker."""
    def fits(k: float, margin: float = 1.0) -> bool:
        return tilt_m * k <= margin * limit_m
    if fits(full):
        if shown is None or shown >= full or fits(full, 0.8):
            return full
    for k in (x for x in _STEPS if x < full):
        if fits(k) and (shown is None or k <= shown or fits(k, 0.8)):
            return k
    return _STEPS[-1]


class TableScene:
    def __init__(self, server: viser.ViserServer, values: dict, root: str = "/table",
                 geom: TableGeometry = TABLE):
        self.server, self.root, self.g = server, root, geom
        self.a, self.b = values["a_mm"] * 1e-3, values["b_mm"] * 1e-3
        self.push_xy = (values["push_x_mm"] * 1e-3, values["push_y_mm"] * 1e-3)
        self.current_full_scale_A = 0.5 * float(values["current_limit_A"])
        #: displacement gain that draws the preset's real air gap as ``drawn_gap``
        self.default_exaggeration = geom.drawn_gap / (values["gap_mm"] * 1e-3)
        self.exaggeration = self.default_exaggeration
        self.mesh_names: list[str] = []
        self.magnets: list[viser.MeshHandle] = []
        self._build()
        self._last: dict[str, object] = {}

    def _add(self, name: str, mesh: meshes.Mesh, color, **kw) -> viser.MeshHandle:
        return scene_render.add_mesh(self.server, self.mesh_names, f"{self.root}/{name}", mesh, color, **kw)

    def _build(self) -> None:
        g, a, b = self.g, self.a, self.b
        self.frame = self.server.scene.add_frame(self.root, show_axes=False, position=(0.0, 0.0, -0.06))
        z_mag_top = g.table_thickness / 2 + g.magnet_height          # top face of the upper magnets
        z_flange = z_mag_top + g.drawn_gap                           # flange bottom (fixed)
        rails = [meshes.box((0, y, z_flange + g.rail_height / 2), (g.rail_length, g.rail_width, g.rail_height))
                 for y in (-b, b)]
        self._add("rails", meshes.merge(rails), colors.RAIL)
        self.body = self.server.scene.add_frame(f"{self.root}/body", show_axes=False)
        L, W = 2 * (a + g.margin), 2 * (b + g.margin)
        self.plate = self._add("body/table", meshes.box((0, 0, 0), (L, W, g.table_thickness)), colors.TABLE_TOP)
        xs, ys = (-a, a, -a, a), (-b, -b, b, b)                      # pair numbering of maglev_core.table.geometry
        for k, (x, y) in enumerate(zip(xs, ys), start=1):
            up = meshes.box((x, y, g.table_thickness / 2 + g.magnet_height / 2),
                            (g.magnet_size, g.magnet_size, g.magnet_height))
            self.magnets.append(self._add(f"body/pair{k}_upper", up, colors.COPPER_IDLE))
            z_low = z_flange + g.rail_height + g.drawn_gap
            low = meshes.box((x, y, z_low + g.magnet_height / 2), (g.magnet_size, g.magnet_size, g.magnet_height))
            self._add(f"body/pair{k}_lower", low, colors.COPPER_IDLE)
            side = math.copysign(1.0, y)
            y_post = y + side * (g.rail_width / 2 + g.post_width)
            top = z_low + g.magnet_height
            post = meshes.box((x, y_post, top / 2), (g.post_width, g.post_width, top))
            arm = meshes.box((x, (y + y_post) / 2, top + g.post_width / 2),
                             (g.post_width, abs(y_post - y) + g.post_width, g.post_width))
            self._add(f"body/pair{k}_bracket", meshes.merge([post, arm]), colors.DARK_STEEL)
        guides = [meshes.box((0, y - math.copysign(g.rail_width / 2 + g.drawn_gap + g.guide_size / 2, y),
                              z_flange + g.rail_height / 2), (g.guide_size, g.guide_size, g.rail_height))
                  for y in (-b, b)]
        self._add("body/guide_magnets", meshes.merge(guides), colors.MAGNET)
        arrow = meshes.arrow(g.push_arrow_length, 0.002)
        arrow.apply_translation((self.push_xy[0], self.push_xy[1], g.table_thickness / 2))
        self.push_arrow = self._add("body/push_arrow", arrow, colors.PUSH, visible=False)
        self.factor_label = self.server.scene.add_label(
            f"{self.root}/factor_label", "", position=(0.0, -(b + g.margin + 0.03), 0.0),
            font_screen_scale=LABEL_SCALE, anchor="top-center")

    def update(self, f: TableFrame) -> None:
        e = self.exaggeration
        z = f.z_um * 1e-6 * e
        # tilt magnified beyond the heave (0.02 mrad is invisible at ×4); a larger tilt is drawn
        # with a smaller factor so the corners stay inside the drawn gap (never clipped: the
        # drawn tilt is always the real one times the factor the label states)
        edge_m = abs(f.roll_mrad) * 1e-3 * self.b + abs(f.pitch_mrad) * 1e-3 * self.a
        et = tilt_factor(e * TILT_EXTRA, edge_m, 0.9 * self.g.drawn_gap, self._last.get("tilt_factor"))
        self._last["tilt_factor"] = et
        ra, pb = f.roll_mrad * 1e-3 * et, f.pitch_mrad * 1e-3 * et
        lowered = "\n(lowered: large tilt)" if et < e * TILT_EXTRA else ""   # own line: stays in view
        text = f"heave drawn ×{e:,.0f}\nroll/pitch drawn ×{et:,.0f}{lowered}"   # two lines: in view at 1280×720
        if text != self._last.get("label"):
            self.factor_label.text = text
            self._last["label"] = text
        pose = np.array([z, ra * self.b, pb * self.a])       # metres at the table edge
        last = self._last.get("pose")
        if last is None or np.max(np.abs(pose - last)) > scene_render.POSITION_EPS_M:   # only what changed
            self.body.position = (0.0, 0.0, z)
            qx = (math.cos(ra / 2), math.sin(ra / 2), 0.0, 0.0)
            qy = (math.cos(pb / 2), 0.0, math.sin(pb / 2), 0.0)
            self.body.wxyz = _qmul(qy, qx)
            self._last["pose"] = pose
        for k, h in enumerate(self.magnets):
            fs = self.current_full_scale_A
            c = colors.current_color(scene_render.quantized(f.currents_A[k], fs), fs)
            if self._last.get(f"m{k}") != c:
                h.color = c
                self._last[f"m{k}"] = c
        if self._last.get("push") != f.pushing:
            self.push_arrow.visible = f.pushing
            self._last["push"] = f.pushing
        if self._last.get("touch") != f.in_contact:
            self.plate.color = colors.BACKUP_CONTACT if f.in_contact else colors.TABLE_TOP
            self._last["touch"] = f.in_contact

    def set_visible(self, visible: bool) -> None:
        self.frame.visible = visible


def _qmul(p, q):
    w1, x1, y1, z1 = p
    w2, x2, y2, z2 = q
    return (w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2)
