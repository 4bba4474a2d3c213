"""Linear analysis of the Maglev Lab systems with python-control and scipy (issue 5).

``analyze(system, values, plots_dir=None) -> dict`` is what ``maglev analyze`` prints.
For the dashboard (fast, < 100 ms each): :func:`stability_badge` and :func:`kg_root_locus`.

Modules, one concept each:

``loops``        closed loops of the Xu 2017 bearing (continuous / sampled as the kernel runs)
``frequency``    frequency responses of the loop's blocks, loop gain, current sensitivity
``ranges``       stable ranges of k_g (Fig. 4: 0 … 934) and k_rc
``root_locus``   k_g locus data
``attenuation``  M_x (eq. 11) and the regeneration spectrum
``margins``      gain/phase margins, sensitivity peak, ISO 14839-3 zone
``speed_sweep``  rotor speeds at which the repetitive controller as set is stable
``badge``        the dashboard's stability badge
``table``        Hu 2009 table: per-axis poles, stable K_p/K_d map, margins
``plots``        PNG figures (``--plots DIR``)
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

from ..params import ParamError
from .badge import stability_badge
from .root_locus import kg_root_locus

__all__ = ["analyze", "stability_badge", "kg_root_locus"]


def analyze(system: str, values: Mapping[str, Any], plots_dir: Path | str | None = None) -> dict:
    """Linear analysis report of ``system`` ("bearing" or "table") at ``values`` (JSON-ready)."""
    if plots_dir is not None:
        plots_dir = Path(plots_dir)
        if plots_dir.exists() and not plots_dir.is_dir():
            raise ParamError(f"--plots: {plots_dir} exists and is not a folder")
        try:
            plots_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ParamError(f"--plots: cannot create {plots_dir}: {exc.strerror}") from None
    if system == "bearing":
        from .bearing_report import report
    elif system == "table":
        from .table import report
    else:
        raise ParamError(f"no linear analysis for system {system!r}")
    return report(dict(values), plots_dir)
