"""Power model of the Hu 2009 table: coil copper loss (the paper gives none).

Each pair has an upper and a lower coil carrying bias ± control current (clipped at zero: a
coil current does not reverse), with ``coil_resistance_ohm`` per coil::

    P(t) = R · Σ_pairs [max(i_bu + i_k, 0)² + max(i_bl − i_k, 0)²]

Applied to the traces after the kernel, like the bearing's ``bearing/power.py``.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np


def power_W(currents_A: Sequence[np.ndarray], v: Mapping[str, Any]) -> np.ndarray:
    """Copper loss over time, W, from the four pairs' control currents."""
    r = v["coil_resistance_ohm"]
    out = np.zeros_like(np.asarray(currents_A[0], dtype=float))
    for i in currents_A:                   # summed pair by pair, in the kernel's former order
        iu = np.maximum(v["bias_upper_A"] + i, 0.0)
        il = np.maximum(v["bias_lower_A"] - i, 0.0)
        out += r * (iu * iu + il * il)
    return out
