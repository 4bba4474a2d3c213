"""Registry of the simulated machines.

Each system module (``maglev_core.bearing``, ``maglev_core.table``) exposes:

``SPACE``
    its :class:`~maglev_core.params.ParamSpace`;
``Simulator``
    its :class:`~maglev_core.simulator.Simulator` subclass;
``run_scenario(values, duration_s=None) -> (traces, report)``
    the preset's scripted scenario, headless, returning the traces and a JSON-ready
    report with at least ``stable``, ``touchdown`` and ``metrics``.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType

#: system name -> module implementing it
MODULES = {
    "bearing": "maglev_core.bearing",
    "table": "maglev_core.table",
    "rotor": "maglev_core.rotor",
}


@dataclass(frozen=True)
class System:
    name: str
    module: ModuleType

    @property
    def space(self):
        return self.module.SPACE

    @property
    def Simulator(self):
        return self.module.Simulator

    def run_scenario(self, values, duration_s=None):
        return self.module.run_scenario(values, duration_s)


_cache: dict[str, System] = {}


def get_system(name: str) -> System:
    if name not in MODULES:
        raise KeyError(f"unknown system {name!r} (known: {', '.join(MODULES)})")
    if name not in _cache:
        _cache[name] = System(name, importlib.import_module(MODULES[name]))
    return _cache[name]
