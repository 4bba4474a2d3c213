"""The Hu 2009 differential maglev table: 3 DOF (heave z, roll α, pitch β), 4 magnet pairs.

Exposes ``SPACE``, ``Simulator`` and ``run_scenario`` (see maglev_core.systems). Model and
interpretation: docs/table.md.
"""

from .params import SPACE
from .scenario import run_scenario
from .simulator import Simulator

__all__ = ["SPACE", "Simulator", "run_scenario"]
