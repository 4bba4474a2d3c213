"""Visual dimensions of the two machines (metres), declared once.

The Xu 2017 machine itself — the rotor's parts (shaft, flywheel, laminations, sensor targets,
backup sleeves) and the stator's planes (actuators, sensors, backup bearings) — is
``maglev_core.rotor.geometry.XU2017``, the description the model's mass, inertias and planes are
computed from; the scenes draw that object. What is declared here only shapes the picture and
never enters a simulation: the stator's radial sizes, its poles and coils, the bias ring, the
sensor probes, the drawn gaps (exaggerated so that motion shows), and the suspended table of
Hu 2009. Where a preset has a value with a physical meaning for the picture (the backup-bearing
clearance), the scene takes it from the preset instead (see ``scene_bearing``).
"""

from __future__ import annotations

from dataclasses import dataclass

from maglev_core.rotor.geometry import XU2017, Machine

__all__ = ["BEARING", "TABLE", "MACHINE", "Machine", "BearingGeometry", "TableGeometry"]


@dataclass(frozen=True)
class BearingGeometry:
    stator_inner: float = 0.020         # inner radius of the stator yoke ring
    stator_outer: float = 0.034
    stator_width: float = 0.022         # axial length of stator, poles and coils
    pole_count: int = 4                 # poles at +X, +Y, -X, -Y of the bearing's axes
    pole_width: float = 0.008           # tangential width of one pole
    air_gap: float = 0.0017             # visual gap pole face <-> lamination (drawn, not simulated)
    coil_depth: float = 0.004           # radial thickness of the winding around a pole
    pm_inner: float = 0.020             # permanent-magnet bias ring beside each stator
    pm_outer: float = 0.030
    pm_width: float = 0.008
    backup_gap: float = 0.0015          # visual backup sleeve <-> backup-bearing gap (drawn)
    backup_outer: float = 0.019
    backup_width: float = 0.006
    sensor_radius: float = 0.003
    sensor_length: float = 0.012
    sensor_gap: float = 0.001           # probe face <-> sensor target (drawn)
    spin_slowdown: float = 100.0        # the drawn rotor turns at speed_hz / spin_slowdown


@dataclass(frozen=True)
class TableGeometry:
    margin: float = 0.025               # table plate beyond the magnet pairs (pairs at ±a, ±b: preset)
    table_thickness: float = 0.008
    rail_width: float = 0.022           # rail flange (ferromagnetic), along world x at y = ±b
    rail_height: float = 0.008
    rail_length: float = 0.24
    magnet_size: float = 0.018          # U-magnet footprint (square)
    magnet_height: float = 0.012
    drawn_gap: float = 0.008            # drawn nominal air gap; the preset's gap_mm sets the exaggeration
    post_width: float = 0.006           # bracket carrying the lower magnet over the flange
    guide_size: float = 0.014           # guide magnets beside the rails
    push_arrow_length: float = 0.05


BEARING = BearingGeometry()
#: the machine both scenes draw (the rotor scene moves its planes to the values' positions)
MACHINE: Machine = XU2017
TABLE = TableGeometry()

#: the default camera of the page (position, look-at), metres; the orbit inset faces it. At
#: 1280×720 the 3D view between the two panels is 488 px wide (portrait): from 1.2× closer the
#: bearing's orbit detail and its "detail … around" label, and the rotor's bearing-B inset and its
#: label, ran past its right edge under the controls panel (tests/test_walk_browser.py)
DEFAULT_CAMERA = ((0.264, -0.36, 0.24), (0.0, 0.0, 0.0))
#: the table (about half the bearing's length) seen from the same direction, closer: from the
#: default camera it filled a quarter of the 3D view's width at 1280×720
TABLE_CAMERA = ((0.154, -0.21, 0.095), (0.0, 0.0, -0.045))
#: each machine's camera, set when it is shown (the others use DEFAULT_CAMERA)
CAMERAS = {"table": TABLE_CAMERA}
