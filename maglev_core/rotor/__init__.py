"""The whole Xu 2017 rotor: two radial bearings A and B, 4 DOF, gyroscopics (docs/rotor.md).

Modules: ``params`` (the bearing's declarations plus the rotor's), ``geometry`` (the machine
description: parts, materials, planes; mass, J_p, J_t with trimesh), ``model`` (4-DOF plant with J_p·Ω coupling),
``cross_feedback`` (gyroscopic compensation), ``rc_tuning`` (closed-form fractional delay),
``chain`` (the sampled loop declared once: the bearing's blocks per channel around the rotor's
own, laid out for four channels), ``kernel`` (the compiled loop, its indices from the chain, the
bearing's block steps), ``simulator``, ``scenario`` (steady as xu2017, or run-up).
"""

from .params import SPACE
from .scenario import run_scenario
from .simulator import Simulator

#: a rotor preset may take a bearing preset (xu2017) as its base: the rotor's SPACE contains the bearing's
BASE_SYSTEMS = ("bearing",)

__all__ = ["SPACE", "Simulator", "run_scenario", "BASE_SYSTEMS"]
