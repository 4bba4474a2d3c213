"""Inertia of the CMG rotor from the 3D geometry the dashboard draws (trimesh mass properties).

The dashboard's bearing scene (``app/scene_bearing.py``, dimensions in ``app/geometry.py``)
draws the rotor as a shaft, a flywheel rim and a web. :func:`rotor_parts` builds the same
three solids with trimesh; :func:`mass_properties` gives their inertia tensor at uniform
density, scaled to the rotor mass (15.7 kg, Table 1). The resulting J_p and J_t are the
preset's ``polar_inertia_kg_m2`` and ``transverse_inertia_kg_m2``; a test recomputes them from
the drawn dimensions so the two cannot drift apart. The shaft axis is trimesh's z.
"""

from __future__ import annotations

import numpy as np
import trimesh


def rotor_parts(shaft_radius: float, shaft_length: float, wheel_radius: float, wheel_width: float,
                web_fraction: float = 0.6, web_width_fraction: float = 0.35) -> list[trimesh.Trimesh]:
    """Shaft, rim (web_fraction·R … R) and web (shaft … web_fraction·R), centred, axis along z."""
    shaft = trimesh.creation.cylinder(radius=shaft_radius, height=shaft_length, sections=96)
    rim = trimesh.creation.annulus(r_min=web_fraction * wheel_radius, r_max=wheel_radius, height=wheel_width,
                                   sections=96)
    web = trimesh.creation.annulus(r_min=shaft_radius, r_max=web_fraction * wheel_radius,
                                   height=web_width_fraction * wheel_width, sections=96)
    return [shaft, rim, web]


def mass_properties(parts: list[trimesh.Trimesh], mass_kg: float) -> dict[str, float]:
    """J_p (about z), J_t (about x through the centre of mass) at uniform density, scaled to ``mass_kg``."""
    volume = sum(p.volume for p in parts)
    density = mass_kg / volume
    com = sum(p.volume * p.center_mass for p in parts) / volume
    tensor = np.zeros((3, 3))
    for p in parts:
        p = p.copy()
        p.density = density
        d = p.center_mass - com
        tensor += p.moment_inertia + p.mass * (d @ d * np.eye(3) - np.outer(d, d))  # parallel axis
    return {"polar_inertia_kg_m2": float(tensor[2, 2]), "transverse_inertia_kg_m2": float(tensor[0, 0]),
            "density_kg_m3": float(density), "volume_m3": float(volume)}
