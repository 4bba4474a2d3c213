"""Visual dimensions of the two machines (metres), declared once.

The papers give the physics (stiffnesses, masses, gains) but not the drawings. The
sizes below are plausible for a control-moment-gyro rotor (Xu 2017) and a small
suspended table (Hu 2009); they only shape the 3D scene and never enter a simulation.
Where a preset has a value with a physical meaning for the picture (the backup-bearing
clearance), the scene takes it from the preset instead (see ``scene_bearing``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class BearingGeometry:
    shaft_radius: float = 0.012         # journal radius under the radial bearings
    shaft_length: float = 0.36
    wheel_radius: float = 0.085         # CMG flywheel
    wheel_width: float = 0.04
    bearing_offset: float = 0.13        # axial distance of each radial bearing from the wheel
    stator_inner: float = 0.020         # inner radius of the stator yoke ring
    stator_outer: float = 0.034
    stator_width: float = 0.022         # axial length of stator, poles and coils
    pole_count: int = 4                 # poles at +X, +Y, -X, -Y of the bearing's axes
    pole_width: float = 0.008           # tangential width of one pole
    air_gap: float = 0.0025             # visual gap pole face <-> journal (drawn, not simulated)
    coil_depth: float = 0.004           # radial thickness of the winding around a pole
    pm_inner: float = 0.020             # permanent-magnet bias ring beside each stator
    pm_outer: float = 0.030
    pm_width: float = 0.008
    backup_gap: float = 0.0015          # visual journal <-> backup-bearing gap (drawn)
    backup_outer: float = 0.019
    backup_width: float = 0.006
    backup_offset: float = 0.045        # axial distance of the backup bearing outboard of the stator
    sensor_radius: float = 0.003
    sensor_length: float = 0.012
    sensor_offset: float = 0.028        # axial distance of the sensor plane inboard of the stator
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
