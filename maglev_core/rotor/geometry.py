"""One description of the Xu 2017 machine: the rotor's parts and the stator's planes (issue 24).

Xu 2017 gives the physics (Table 1: m = 15.7 kg, the bearing gains) but no drawing. This
module is the drawing, declared once: the rotor's solid parts (shaft, flywheel hub, web and
rim, a lamination stack under each actuator, a sensor target under each sensor, a backup
sleeve under each backup bearing), each with a material of real density (no scaling), and the
stator's planes (actuators A/B, sensors A/B, backup bearings A/B) at axial positions measured
from the flywheel's mid-plane. Two things are computed from it:

- the model's values (:meth:`Machine.model_values`): mass, centre of mass, J_p and J_t from
  trimesh's mass properties of every part (parallel-axis theorem to the common centre of
  mass), and the plane positions measured from the centre of mass — the preset
  ``xu2017-rotor`` holds exactly these (a test recomputes them);
- the 3D scene (``app/scene_bearing.py``, ``app/scene_rotor.py``) draws the same parts and
  planes (``app/geometry.py`` then only adds the stator's visual sizes).

Dimensions. With steel (7810 kg/m³) the drawing the dashboard had before (24 mm shaft, a
170 mm × 40 mm wheel) weighs 6.7 kg, not 15.7 kg; its inertias had been scaled to 15.7 kg,
i.e. a uniform 18 400 kg/m³. Here the flywheel is sized so that the steel rotor weighs the
paper's 15.7 kg: rim 150–210 mm diameter × 86.2 mm wide, web 60–150 mm × 16 mm, hub 24–60 mm ×
60 mm on a 24 mm × 360 mm shaft — a plausible CMG wheel (rim tip speed 132 m/s at 200 Hz).
J_p/J_t is then ≈ 1.4 (a disc-dominated rotor), not the scaled drawing's 0.90.

Axis: trimesh's z is the spin axis here (the model's z); the scene maps it to world x.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Mapping

import numpy as np

#: kinds of plane on the stator side, each a pair (A at negative z, B at positive z)
PLANE_KINDS = ("bearing", "sensor", "backup")


@dataclass(frozen=True)
class Material:
    name: str
    density_kg_m3: float


STEEL = Material("steel (AISI 4340)", 7810.0)
LAMINATION = Material("silicon-steel laminations (M270, stacking 0.97)", 7650.0 * 0.97)
BEARING_STEEL = Material("bearing steel (AISI 52100)", 7810.0)


@dataclass(frozen=True)
class Part:
    """A solid of revolution about the spin axis: annulus r_in…r_out (r_in = 0: a cylinder),
    ``length_m`` long, centred at axial position ``z_m`` (from the flywheel mid-plane)."""

    name: str
    material: Material
    r_in_m: float
    r_out_m: float
    length_m: float
    z_m: float = 0.0

    def mesh(self, sections: int = 128):
        """The trimesh solid (axis z), for the mass properties and the scene."""
        import trimesh   # noqa: PLC0415 - the kernel and the CLI never need it

        if self.r_in_m > 0.0:
            m = trimesh.creation.annulus(r_min=self.r_in_m, r_max=self.r_out_m, height=self.length_m,
                                         sections=sections)
        else:
            m = trimesh.creation.cylinder(radius=self.r_out_m, height=self.length_m, sections=sections)
        m.apply_translation([0.0, 0.0, self.z_m])
        m.density = self.material.density_kg_m3
        return m


@dataclass(frozen=True)
class Machine:
    """The rotor's dimensions and materials and the stator's planes (metres, from the wheel's mid-plane).

    Plane positions are (A, B) pairs; the rotor parts under them (laminations, sensor targets,
    backup sleeves) are placed at those planes, so moving a plane moves its rotor part too."""

    planes: dict[str, tuple[float, float]] = field(default_factory=lambda: {
        "bearing": (-0.130, 0.130),   # actuator (stator) mid-planes
        "sensor": (-0.102, 0.102),    # 28 mm inboard of the stators
        "backup": (-0.175, 0.175),    # 45 mm outboard of the stators
    })
    shaft_radius_m: float = 0.012
    shaft_length_m: float = 0.360
    hub_radius_m: float = 0.030
    hub_length_m: float = 0.060
    web_radius_m: float = 0.075        # web from the hub to here, the rim from here out
    web_length_m: float = 0.016
    wheel_radius_m: float = 0.105
    rim_length_m: float = 0.0862       # sized for 15.7 kg in steel (module docstring)
    lamination_radius_m: float = 0.0128
    lamination_length_m: float = 0.022  # = the stator's axial length
    target_radius_m: float = 0.0130
    target_length_m: float = 0.010
    sleeve_radius_m: float = 0.0130
    sleeve_length_m: float = 0.008
    shaft: Material = STEEL
    wheel: Material = STEEL
    laminations: Material = LAMINATION
    targets: Material = STEEL
    sleeves: Material = BEARING_STEEL

    # ------------------------------------------------------------------ the parts
    def parts(self) -> tuple[Part, ...]:
        r0 = self.shaft_radius_m
        out = [Part("shaft", self.shaft, 0.0, r0, self.shaft_length_m),
               Part("hub", self.wheel, r0, self.hub_radius_m, self.hub_length_m),
               Part("web", self.wheel, self.hub_radius_m, self.web_radius_m, self.web_length_m),
               Part("rim", self.wheel, self.web_radius_m, self.wheel_radius_m, self.rim_length_m)]
        for kind, name, mat, r, length in (("bearing", "lamination", self.laminations, self.lamination_radius_m,
                                            self.lamination_length_m),
                                           ("sensor", "target", self.targets, self.target_radius_m,
                                            self.target_length_m),
                                           ("backup", "sleeve", self.sleeves, self.sleeve_radius_m,
                                            self.sleeve_length_m)):
            for end, z in zip("AB", self.planes[kind]):
                out.append(Part(f"{name}_{end}", mat, r0, r, length, z))
        return tuple(out)

    def part(self, name: str) -> Part:
        return next(p for p in self.parts() if p.name == name)

    # ------------------------------------------------------------------ mass properties
    @cached_property
    def mass_properties(self) -> dict[str, Any]:
        """Mass, centre of mass (z), J_p, J_t (about the centre of mass), from trimesh per part."""
        meshes = [p.mesh() for p in self.parts()]
        mass = sum(m.mass for m in meshes)
        com = sum(m.mass * m.center_mass for m in meshes) / mass
        tensor = np.zeros((3, 3))
        for m in meshes:
            d = m.center_mass - com
            tensor += m.moment_inertia + m.mass * (d @ d * np.eye(3) - np.outer(d, d))   # parallel axis
        return {"mass_kg": float(mass), "com_z_m": float(com[2]), "polar_inertia_kg_m2": float(tensor[2, 2]),
                "transverse_inertia_kg_m2": float(0.5 * (tensor[0, 0] + tensor[1, 1])),
                "part_mass_kg": {p.name: float(m.mass) for p, m in zip(self.parts(), meshes)}}

    @cached_property
    def com_z_m(self) -> float:
        """Centre of mass from the solids' closed-form masses (no trimesh: the scene needs it on a
        start that reads its meshes from the cache); equal to trimesh's to round-off, as every part
        is a polygon of the same sections whose volume is the same fraction of the exact one."""
        hands = [(p, hand_mass_properties(p)["mass_kg"]) for p in self.parts()]
        return sum(m * p.z_m for p, m in hands) / sum(m for _, m in hands)

    def model_values(self) -> dict[str, float]:
        """The rotor Params this machine gives: mass, J_p, J_t and every plane from the centre of mass."""
        mp = self.mass_properties
        out = {k: mp[k] for k in ("mass_kg", "polar_inertia_kg_m2", "transverse_inertia_kg_m2")}
        for kind in PLANE_KINDS:
            for end, z in zip("ab", self.planes[kind]):
                out[f"{kind}_{end}_z_m"] = z - self.com_z_m
        return out

    # ------------------------------------------------------------------ variants
    def with_planes(self, **planes: tuple[float, float]) -> "Machine":
        """This machine with some planes moved (``sensor=(zA, zB)``, from the wheel's mid-plane)."""
        unknown = set(planes) - set(PLANE_KINDS)
        if unknown:
            raise ValueError(f"unknown plane kind(s) {sorted(unknown)}; known: {', '.join(PLANE_KINDS)}")
        return dataclasses.replace(self, planes={**self.planes, **{k: (float(a), float(b))
                                                                    for k, (a, b) in planes.items()}})

    def for_values(self, v: Mapping[str, Any]) -> "Machine":
        """This machine with its planes where the values ``v`` put them (the model's z is from the
        centre of mass; this machine's centre of mass is kept)."""
        com = self.com_z_m
        moved = {k: (float(v[f"{k}_a_z_m"]) + com, float(v[f"{k}_b_z_m"]) + com)
                 for k in PLANE_KINDS if f"{k}_a_z_m" in v and f"{k}_b_z_m" in v}
        if all(math.isclose(moved[k][j], self.planes[k][j], abs_tol=1e-12) for k in moved for j in (0, 1)):
            return self
        return self.with_planes(**moved)


#: the machine the preset ``xu2017-rotor`` and both 3D scenes are made of
XU2017 = Machine()


def hand_mass_properties(part: Part) -> dict[str, float]:
    """Closed forms for a homogeneous annulus: m = ρπ(r_o² − r_i²)L, J_p = m(r_o² + r_i²)/2,
    J_t (about its own centre) = m(3(r_o² + r_i²) + L²)/12 — the check of trimesh's numbers."""
    ri, ro, length = part.r_in_m, part.r_out_m, part.length_m
    m = part.material.density_kg_m3 * math.pi * (ro * ro - ri * ri) * length
    return {"mass_kg": m, "polar_inertia_kg_m2": 0.5 * m * (ro * ro + ri * ri),
            "transverse_inertia_kg_m2": m * (3.0 * (ro * ro + ri * ri) + length * length) / 12.0}
