"""One machine description (issue 24): the rotor's parts at real densities give the model's mass,
J_p, J_t and planes (trimesh, checked against closed forms), and the 3D scene draws the same object."""

from __future__ import annotations

import math

import numpy as np
import pytest

from maglev_core.presets import load_preset
from maglev_core.rotor import geometry, model

XU = geometry.XU2017


@pytest.mark.parametrize("name", [p.name for p in XU.parts()])
def test_each_parts_mass_and_inertia_equal_the_closed_forms(name):
    """trimesh's mass properties of every part within 0.5 % of the annulus/cylinder formulas."""
    part = XU.part(name)
    mesh = part.mesh()
    hand = geometry.hand_mass_properties(part)
    assert mesh.mass == pytest.approx(hand["mass_kg"], rel=5e-3)
    inertia = mesh.moment_inertia
    assert inertia[2, 2] == pytest.approx(hand["polar_inertia_kg_m2"], rel=5e-3)
    assert inertia[0, 0] == pytest.approx(hand["transverse_inertia_kg_m2"], rel=5e-3)
    assert inertia[1, 1] == pytest.approx(hand["transverse_inertia_kg_m2"], rel=5e-3)


def test_whole_rotor_equals_the_parallel_axis_sum_of_the_closed_forms():
    """Mass, J_p, J_t of the assembly = Σ closed forms (J_t + m·z² about the centre of mass) ≤ 0.5 %;
    real densities, no scaling: steel parts at 7810 kg/m³, the whole at Table 1's 15.7 kg (0.1 %)."""
    hands = [(p, geometry.hand_mass_properties(p)) for p in XU.parts()]
    m = sum(h["mass_kg"] for _, h in hands)
    com = sum(h["mass_kg"] * p.z_m for p, h in hands) / m
    jp = sum(h["polar_inertia_kg_m2"] for _, h in hands)
    jt = sum(h["transverse_inertia_kg_m2"] + h["mass_kg"] * (p.z_m - com) ** 2 for p, h in hands)
    mp = XU.mass_properties
    assert mp["mass_kg"] == pytest.approx(m, rel=5e-3)
    assert mp["polar_inertia_kg_m2"] == pytest.approx(jp, rel=5e-3)
    assert mp["transverse_inertia_kg_m2"] == pytest.approx(jt, rel=5e-3)
    assert mp["com_z_m"] == pytest.approx(com, abs=1e-9) and XU.com_z_m == pytest.approx(com, abs=1e-12)
    assert XU.part("rim").material.density_kg_m3 == 7810.0 and XU.part("shaft").material.density_kg_m3 == 7810.0
    assert mp["mass_kg"] == pytest.approx(15.7, rel=1e-3)
    # the disc-dominated steel rotor: J_p/J_t ≈ 1.4 (the drawing scaled to 18 400 kg/m³ gave 0.90)
    assert 1.3 < mp["polar_inertia_kg_m2"] / mp["transverse_inertia_kg_m2"] < 1.5


def test_the_preset_holds_the_descriptions_values():
    """xu2017-rotor's J_p, J_t, mass and actuator/backup planes are the machine description's."""
    v = load_preset("xu2017-rotor").values
    want = XU.model_values()
    assert v["mass_kg"] == pytest.approx(want["mass_kg"], rel=1e-3)          # Table 1's 15.7 kg
    for k in ("polar_inertia_kg_m2", "transverse_inertia_kg_m2"):
        assert v[k] == pytest.approx(want[k], rel=1e-4), k
    for k in ("bearing_a_z_m", "bearing_b_z_m", "backup_a_z_m", "backup_b_z_m"):
        assert v[k] == pytest.approx(want[k], abs=1e-9), k
    # the drawn sensors sit 28 mm inboard of the actuators
    assert XU.planes["sensor"] == pytest.approx((-0.102, 0.102))


def test_an_unbalanced_machine_has_its_planes_from_the_centre_of_mass():
    """Moving the backup bearing B outward moves its sleeve, hence the centre of mass, and every
    model plane is measured from the new centre of mass."""
    moved = XU.with_planes(backup=(-0.175, 0.178))
    com = moved.mass_properties["com_z_m"]
    assert com > 0.0 and moved.com_z_m == pytest.approx(com, abs=1e-9)
    mv = moved.model_values()
    assert mv["bearing_b_z_m"] == pytest.approx(0.13 - com) and mv["backup_b_z_m"] == pytest.approx(0.178 - com)
    with pytest.raises(ValueError, match="unknown plane"):
        XU.with_planes(sensors=(0.0, 0.1))


def _sensor_x(scene, side: str) -> float:
    """Mean world x (axial) of the scene's sensor probe mesh on ``side``."""
    handle = next(h for h in scene.server.scene._handle_from_node_name.values()   # noqa: SLF001
                  if getattr(h, "name", "").endswith(f"{side}/sensor_x"))
    return float(np.mean(np.asarray(handle.vertices)[:, 0]))


def test_moving_a_sensor_plane_moves_the_models_plane_and_the_scenes_mesh():
    """One object: the machine with sensor A moved 10 mm gives the model another sensor plane
    (its output matrix changes) and the scene another sensor mesh, by the same 10 mm."""
    viser = pytest.importorskip("viser")
    from app.scene_rotor import RotorScene
    from servers import free_port

    base = dict(load_preset("xu2017-rotor").values)
    moved = XU.with_planes(sensor=(-0.092, 0.102))
    xs = {}
    ts = {}
    server = viser.ViserServer(host="127.0.0.1", port=free_port(), verbose=False)
    try:
        for name, machine in (("drawn", XU), ("moved", moved)):
            values = {**base, **machine.model_values()}
            ts[name] = model.plane_matrix(model.positions(values, "sensor"))
            scene = RotorScene(server, values, root=f"/{name}", machine=machine)
            xs[name] = _sensor_x(scene, f"/{name}/left")
    finally:
        server.stop()
    com = moved.mass_properties["com_z_m"]
    assert ts["moved"][0, 2] == pytest.approx(-0.092 - com) and ts["drawn"][0, 2] == pytest.approx(-0.102)
    assert xs["drawn"] == pytest.approx(-0.102, abs=1e-6)
    assert xs["moved"] == pytest.approx(-0.092 - com, abs=1e-6)
    assert not math.isclose(xs["moved"], xs["drawn"])
