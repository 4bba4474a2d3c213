"""Small trimesh helpers: primitives placed with an axis, a radius and an angle.

Conventions shared by both scenes: metres, viser's +Z up. The bearing's rotor axis is
world +X; its radial axes X and Y lie in the world y-z plane at 45 deg to the vertical
(gravity loads both, as in Xu 2017). An angle ``theta`` in that plane is measured from
the bearing's X axis towards its Y axis.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh
from trimesh.transformations import rotation_matrix, translation_matrix

S2 = math.sqrt(0.5)
BEARING_X = np.array([0.0, S2, S2])    # world direction of the bearing's X axis
BEARING_Y = np.array([0.0, -S2, S2])   # world direction of the bearing's Y axis
_X = [1.0, 0.0, 0.0]
_Y = [0.0, 1.0, 0.0]


def radial_dir(theta: float) -> np.ndarray:
    """World unit vector at angle ``theta`` (rad) in the bearing plane."""
    return math.cos(theta) * BEARING_X + math.sin(theta) * BEARING_Y


def _about_shaft(theta: float) -> np.ndarray:
    # rotation about world x taking local +z to radial_dir(theta): phi = theta - 45 deg
    return rotation_matrix(theta - math.pi / 4, _X)


def ring(r_in: float, r_out: float, width: float, x: float) -> trimesh.Trimesh:
    """Annulus around the shaft axis, centred at axial position ``x``."""
    m = trimesh.creation.annulus(r_min=r_in, r_max=r_out, height=width, sections=64)
    m.apply_transform(translation_matrix([x, 0, 0]) @ rotation_matrix(math.pi / 2, _Y))
    return m


def disc(radius: float, width: float, x: float, sections: int = 64) -> trimesh.Trimesh:
    """Solid cylinder on the shaft axis, centred at axial position ``x``."""
    m = trimesh.creation.cylinder(radius=radius, height=width, sections=sections)
    m.apply_transform(translation_matrix([x, 0, 0]) @ rotation_matrix(math.pi / 2, _Y))
    return m


def radial_box(theta: float, r0: float, r1: float, tangential: float, axial: float,
               x: float) -> trimesh.Trimesh:
    """Box spanning radii ``r0..r1`` in direction ``theta``, centred at axial ``x``."""
    m = trimesh.creation.box(extents=[axial, tangential, r1 - r0])
    m.apply_transform(translation_matrix([x, 0, 0]) @ _about_shaft(theta)
                      @ translation_matrix([0, 0, 0.5 * (r0 + r1)]))
    return m


def radial_rod(theta: float, r0: float, r1: float, radius: float, x: float) -> trimesh.Trimesh:
    """Cylinder along direction ``theta`` from radius ``r0`` to ``r1`` (a probe)."""
    m = trimesh.creation.cylinder(radius=radius, height=r1 - r0, sections=24)
    m.apply_transform(translation_matrix([x, 0, 0]) @ _about_shaft(theta)
                      @ translation_matrix([0, 0, 0.5 * (r0 + r1)]))
    return m


def box(center: tuple[float, float, float], extents: tuple[float, float, float]) -> trimesh.Trimesh:
    m = trimesh.creation.box(extents=list(extents))
    m.apply_translation(center)
    return m


def arrow(length: float, radius: float) -> trimesh.Trimesh:
    """Arrow pointing down (-Z) with its tip at the origin."""
    shaft = trimesh.creation.cylinder(radius=radius, height=0.7 * length, sections=16)
    shaft.apply_translation([0, 0, 0.3 * length + 0.35 * length])
    head = trimesh.creation.cone(radius=2.5 * radius, height=0.3 * length, sections=16)
    head.apply_transform(translation_matrix([0, 0, 0.3 * length]) @ rotation_matrix(math.pi, _X))
    return trimesh.util.concatenate([shaft, head])


def merge(meshes: list[trimesh.Trimesh]) -> trimesh.Trimesh:
    return trimesh.util.concatenate(meshes)
