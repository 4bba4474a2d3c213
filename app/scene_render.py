"""How the 3D view is lit and shaded: chosen so that one frame is cheap to draw.

The scene changes at ~30 Hz (the rotor moves and spins), and viser's client renders on
demand: every change opens a 250 ms window of continuous frames. So the cost of one
frame decides whether the page's main thread has time left for the plots and the
controls. Measured in headless Chromium with software WebGL (SwiftShader, 1400×1000,
``benchmarks/bench_dashboard.py``): viser's default image-based lighting (an HDR
environment map) and the shadow-casting default lights cost about 250 ms per frame and
saturated the main thread (3–4 frames/s, 2–4 JavaScript timers/s); without the
environment map and without shadows a frame costs a fraction of that. Plain lights do the
job for machined parts: one ambient and the default directional lights, no shadows.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import viser

if TYPE_CHECKING:
    from .meshes import Mesh


def configure(server: viser.ViserServer) -> None:
    """Cheap lighting for every client: no environment map, no shadow maps."""
    server.scene.configure_environment_map(None)
    server.scene.configure_default_lights(enabled=True, cast_shadow=False)
    server.scene.add_light_ambient("/lights/ambient", intensity=0.35)


#: keyword arguments of every scene mesh: no shadow passes
MESH_KW = {"cast_shadow": False, "receive_shadow": False}

#: a coil's colour takes one of this many steps per sign of its current: a 200 Hz ripple
#: of a few per cent does not re-send eight colours every frame
COLOR_STEPS = 12
#: a drawn pose change smaller than this (metres in the scene, ≈ 1/8 pixel at the default
#: camera) is not sent
POSITION_EPS_M = 5e-5


def quantized(current_A: float, full_scale_A: float) -> float:
    """The current rounded to the colour map's steps (what :func:`colors.current_color` sees)."""
    if full_scale_A <= 0:
        return 0.0
    return round(current_A / full_scale_A * COLOR_STEPS) / COLOR_STEPS * full_scale_A


def add_mesh(server: viser.ViserServer, names: list[str], path: str, mesh: Mesh, color,
             **kw) -> viser.MeshHandle:
    """Add a mesh (app/meshes.py) to the scene with the cheap material settings; record its path in ``names``."""
    names.append(path)
    return server.scene.add_mesh_simple(path, np.asarray(mesh.vertices, np.float32),
                                        np.asarray(mesh.faces, np.uint32), color=color, **{**MESH_KW, **kw})
