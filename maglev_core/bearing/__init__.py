"""Xu 2017: low-power control of a hybrid magnetic bearing (PID + C_g + repetitive control).

Modules: ``params`` (declarations), ``plant`` (eq. 1-3), ``pid``, ``integral_feedback``
(eq. 7-8), ``repetitive`` (eq. 9-14), ``power`` (supply model), ``kernel`` (the sampled
loop), ``simulator`` (values → coefficients → traces), ``scenario`` (the preset's run).
"""

from .params import SPACE
from .scenario import run_scenario
from .simulator import Simulator

__all__ = ["SPACE", "Simulator", "run_scenario"]
