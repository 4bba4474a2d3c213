"""The dashboard's Campbell job, run in the analysis child process (``python -m app.stability``).

Every number comes from :func:`maglev_core.analysis.rotor.campbell.campbell` (31 speeds
0–400 Hz, every rotor mode of the sampled closed loop, forward/backward whirl, unstable
stretches with every block as switched, the repetitive controller included) and :func:`~maglev_core.analysis.rotor.campbell.modes_at` (the modes at the set
speed); the picture is :func:`maglev_core.analysis.rotor.plots.draw_campbell`, the same drawing
as ``maglev analyze xu2017-rotor --plots``, rendered to a small RGB array.

The diagram does not depend on the set speed, only its marker does: the 31-speed computation is
kept per set of the other values (:data:`_MEMO`), so a speed change only redraws (and computes
the modes at the new speed): the picture is kept with it and the marker painted on a copy.
No viser here.
"""

from __future__ import annotations

import functools
import time
from collections import OrderedDict
from typing import Any, Mapping

MEMO_SIZE = 8
_MEMO: OrderedDict = OrderedDict()
#: the picture: 4.4 × 4.6 in at 150 dpi is 660 × 690 px, the presentation panel's width at its
#: natural size (viser scales an image down to the panel, never up), its text 11 pt = 23 px
#: there and 12.5 px in the normal panel (360 px wide at 1280×720; 8 pt read ≈ 9 px there); the
#: legend below the axes, outside the data
IMAGE_INCHES = (4.4, 4.6)
IMAGE_DPI = 150
IMAGE_PX = (round(IMAGE_INCHES[1] * IMAGE_DPI), round(IMAGE_INCHES[0] * IMAGE_DPI))   # height, width
FONT_PT = 11.0


@functools.cache
def ignored_params() -> frozenset:
    """Names of the rotor's Params the diagram does not depend on: the groups that do not enter the
    linear loop (disturbances, gimbal moment, run-up, power model, limits) and what the rotor does
    not run. ``speed_hz`` is not among them: it moves the diagram's marker."""
    from maglev_core.bearing.params import DISTURBANCE, LIMITS, POWER
    from maglev_core.rotor.params import GIMBAL, NOT_RUN, RUNUP, SPACE

    groups = (DISTURBANCE, GIMBAL, RUNUP, POWER, LIMITS)
    return frozenset(p.name for p in SPACE if p.group in groups and p.name != "speed_hz") | set(NOT_RUN)


@functools.cache
def loop_params() -> frozenset:
    """Names of the rotor's Params the panel depends on (its cache key, app/stability.py)."""
    from maglev_core.rotor.params import SPACE

    return frozenset(p.name for p in SPACE) - ignored_params()


def _diagram(v: Mapping[str, Any]) -> tuple[tuple, float]:
    """((Campbell data, picture, its axes), seconds it took; 0 when kept from an earlier request)."""
    from maglev_core.analysis.rotor import campbell

    skip = ignored_params() | {"speed_hz"}
    key = tuple(sorted((k, val) for k, val in v.items() if k not in skip))
    if key in _MEMO:
        _MEMO.move_to_end(key)
        return _MEMO[key], 0.0
    t0 = time.perf_counter()
    camp = campbell.campbell(v)
    _MEMO[key] = (camp, *render(camp))
    while len(_MEMO) > MEMO_SIZE:
        _MEMO.popitem(last=False)
    return _MEMO[key], time.perf_counter() - t0


#: the marker of the set speed, painted on the kept picture (RGB, px wide)
MARKER_RGB = (47, 158, 68)
MARKER_PX = 2


def render(camp: dict) -> tuple[Any, tuple[float, float, int, int]]:
    """The diagram without the speed marker as an RGB array (matplotlib, Agg), and where its
    axes are: (pixel column of 0 Hz, pixels per Hz, top row, bottom row)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from maglev_core.analysis.rotor.plots import draw_campbell

    fig = plt.figure(figsize=IMAGE_INCHES, dpi=IMAGE_DPI)
    try:
        ax = fig.add_axes((0.16, 0.38, 0.80, 0.52))   # fixed: tight_layout doubled the drawing time
        draw_campbell(ax, None, camp, fontsize=FONT_PT, legend_below=True, set_speed_line=True)
        ax.set_title(f"Campbell diagram, closed loop:\n{camp['blocks']}", fontsize=FONT_PT)
        fig.canvas.draw()
        img = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()
        h = img.shape[0]
        (x0, y0), (x1, y1) = ax.transData.transform([(0.0, 0.0), (camp["speeds_hz"][-1], 450.0)])
        return img, (float(x0), float((x1 - x0) / camp["speeds_hz"][-1]), int(round(h - y1)), int(round(h - y0)))
    finally:
        plt.close(fig)


def mark_speed(img: Any, where: tuple[float, float, int, int], speed_hz: float) -> Any:
    """A copy of the picture with the set speed as a green vertical line."""
    x0, px_per_hz, top, bottom = where
    out = img.copy()
    col = int(round(x0 + px_per_hz * speed_hz))
    lo, hi = max(col - MARKER_PX // 2, 0), min(col - MARKER_PX // 2 + MARKER_PX, out.shape[1])
    out[top:bottom, lo:hi] = MARKER_RGB
    return out


def rotor_campbell(v: Mapping[str, Any]) -> dict:
    """The Campbell panel's result: the picture, the unstable stretches, the modes at the set speed
    (of the loop as it runs: without RC where the RC guard holds it off) and the guard's reason."""
    from maglev_core.analysis.rotor import campbell
    from maglev_core.rotor import rc_guard

    (camp, picture, where), t_diagram = _diagram(v)
    t0 = time.perf_counter()
    # the RC guard as the CLI scenarios run it (rotor.rc_guard): outside its stable band RC is held
    # off, and the set speed's verdict is then the loop's as it runs, without RC
    held = rc_guard.held_off(v)
    now = campbell.modes_at(v, float(v["speed_hz"]), rc=False if held else None)
    image = mark_speed(picture, where, float(v["speed_hz"]))
    return {"image": image, "unstable_stretches_hz": camp["unstable_stretches_hz"],
            "speeds_hz": camp["speeds_hz"], "cross_feedback": camp["cross_feedback"],
            "blocks": camp["blocks"], "rc": camp["rc"], "note": now.get("note"), "rc_held_off": held,
            "n_modes": sum(len(r["modes"]) for r in camp["rows"]), "at_speed": now,
            "diagram_s": t_diagram, "speed_s": time.perf_counter() - t0, "recomputed": t_diagram > 0}


__all__ = ["rotor_campbell", "render", "mark_speed", "ignored_params", "loop_params"]
