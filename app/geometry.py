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
    table_length: float = 0.40          # along the rails (world x)
    table_width: float = 0.30           # across the rails (world y)
    table_thickness: float = 0.012
    rail_gap_below: float = 0.035       # rail flange bottom above the table top
    rail_width: float = 0.03
    rail_height: float = 0.012
    rail_length: float = 0.60
    magnet_size: float = 0.028          # U-magnet footprint (square)
    magnet_height: float = 0.016
    nominal_gap: float = 0.004          # drawn air gap magnet pole <-> rail flange
    guide_size: float = 0.024           # guide magnets on the table's sides
    push_arrow_length: float = 0.08


BEARING = BearingGeometry()
TABLE = TableGeometry()
