"""The dashboard's linear-analysis jobs, run in a child process (``python -m app.stability``).

Why a process and not a thread: ``numpy.linalg.eigvals`` holds the GIL for its whole LAPACK
call (measured: a Python thread got 9 % of its ticks during a 600-state eigvals), and the
sampled loop with repetitive control has 108 states at 200 Hz, ~520 at 40 Hz. In a thread of
the dashboard process that would stall the simulation thread; in a child process (one BLAS
thread, lower priority) it cannot. Importing python-control (~4 s) also happens there, off
the dashboard's start-up.

Every number comes from :mod:`maglev_core.analysis`; this module only calls it and packs the
results (JSON-like dicts, plus a small RGB image of the k_g root locus). No viser here.

Protocol (pickle over the child's stdin/stdout): request ``(job_id, kind, values)``, reply
``(job_id, kind, result | None, error_text | None)``. ``kind`` is one of :data:`JOBS`.
"""

from __future__ import annotations

import math
import os
import pickle
import sys
import traceback
from typing import Any, Mapping

#: jobs per machine, in the order the worker runs them (fast first)
JOBS = {"bearing": ("badge", "bode", "locus", "bands", "kg_range"), "table": ("table_badge",)}


def _depends_on(kind: str) -> frozenset | None:
    """Names of the Params a bearing job reads, from the blocks chain.py declares (None: all)."""
    from maglev_core.bearing import chain

    return {"badge": chain.linear_params(), "bode": chain.linear_params(),
            "locus": chain.linear_params(without_blocks=("rc",)),          # PID + C_g (Fig. 4) loop
            "bands": chain.linear_params(without_params=("speed_hz",)),    # sweeps the speed itself
            "kg_range": chain.linear_params(without_blocks=("rc",), without_params=("kg",))}.get(kind)


def cache_key(kind: str, values: Mapping[str, Any]) -> tuple:
    """The values a job depends on (a result is reused while they are unchanged)."""
    keep = _depends_on(kind)
    return (kind,) + tuple(sorted((k, v) for k, v in values.items() if keep is None or k in keep))


# ------------------------------------------------------------------------------ the jobs
def locus_model(v: Mapping[str, Any]) -> str:
    """The sampled loop as the kernel runs it (with its computation delay, if any)."""
    return "sampled_delay" if int(v.get("compute_delay_samples", 0)) else "sampled"


def bearing_badge(v: Mapping[str, Any]) -> dict:
    from maglev_core.analysis import stability_badge

    return stability_badge(v)


def bearing_locus(v: Mapping[str, Any]) -> dict:
    """k_g root locus (PID + C_g, sampled as the kernel runs) and a picture of it."""
    import numpy as np

    from maglev_core.analysis import kg_root_locus

    kg_now = float(v["kg"])
    gains = np.unique(np.concatenate([np.linspace(0.0, max(1500.0, 1.2 * kg_now), 201), [kg_now]]))
    loc = kg_root_locus(v, gains=gains, model=locus_model(v))
    re, im = np.asarray(loc["poles_real"]), np.asarray(loc["poles_imag"])
    stable = re.max(axis=1) <= 1e-9
    loc["grid_stable"] = stable.tolist()
    loc["current_stable"] = bool(max(p[0] for p in loc["current_poles"]) <= 1e-9)
    loc["image"] = render_locus(np.asarray(loc["kg"]), re, im, stable, kg_now, loc["current_poles"])
    return loc


def bearing_kg_range(v: Mapping[str, Any]) -> dict:
    """Stable range of k_g, sampled as the kernel runs (``ranges.kg_range``, bisected)."""
    from maglev_core.analysis.bearing import ranges

    model = locus_model(v)
    vv = dict(v)
    lo_hi = ranges.kg_range(vv, model)
    if lo_hi is None:   # the current k_g is outside: search from a small positive gain
        vv["kg"] = 1.0
        lo_hi = ranges.kg_range(vv, model)
    return {"model": model, "range": None if lo_hi is None else [max(0.0, lo_hi[0]), lo_hi[1]]}


def bearing_bands(v: Mapping[str, Any]) -> dict:
    from maglev_core.analysis.bearing import speed_sweep

    s = speed_sweep.sweep(v)
    return {"bands_hz": s["bands_hz"], "krc": float(v["krc"]), "enable_rc": bool(v["enable_rc"])}


def table_badge(v: Mapping[str, Any]) -> dict:
    from maglev_core.analysis.table.badge import table_badge as badge

    return badge(v)


def bearing_bode(v: Mapping[str, Any]) -> dict:
    """Open-loop Bode, |S| and margins for the "Bode / ISO" view (analysis/bode.py)."""
    from maglev_core.analysis.bearing.bode import bode_view

    return bode_view(v)


RUNNERS = {"badge": bearing_badge, "bode": bearing_bode, "locus": bearing_locus, "bands": bearing_bands, "kg_range": bearing_kg_range,
           "table_badge": table_badge}


def render_locus(kg, re, im, stable, kg_now: float, current_poles) -> Any:
    """The locus as an RGB array (matplotlib, Agg): grey where stable, red where a pole is in
    the right half plane, the poles at the current k_g as black crosses."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(4.0, 3.0), dpi=90)
    try:
        hz = 1 / (2 * math.pi)
        for sel, colour, label in ((stable, "#868e96", "stable k_g"), (~stable, "#e03131", "unstable k_g")):
            if sel.any():
                ax.scatter(re[sel].ravel(), im[sel].ravel() * hz, s=3, c=colour, label=label, linewidths=0)
        cp = np.asarray(current_poles)
        ax.scatter(cp[:, 0], cp[:, 1] * hz, marker="x", s=40, c="k", label=f"k_g = {kg_now:g}", zorder=5)
        ax.axvline(0.0, color="k", lw=0.6)
        ax.set_xlim(-400, 250)
        ax.set_ylim(-120, 120)
        ax.set_xlabel("Re s [1/s]")
        ax.set_ylabel("Im s / 2π [Hz]")
        ax.set_title("k_g root locus (PID + C_g, sampled)", fontsize=9)
        ax.legend(fontsize=7, loc="lower left", markerscale=2)
        ax.tick_params(labelsize=7)
        fig.tight_layout()
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()
    finally:
        plt.close(fig)


def run_job(kind: str, values: Mapping[str, Any]) -> Any:
    return RUNNERS[kind](values)


# ------------------------------------------------------------------------------ the child
def main() -> int:
    """Serve jobs on stdin/stdout until stdin closes."""
    proto_out = os.fdopen(os.dup(1), "wb")
    os.dup2(2, 1)                       # stray prints go to stderr, never into the protocol
    proto_in = sys.stdin.buffer
    try:
        os.nice(5)                      # the simulation (parent process) wins any contention
    except OSError:
        pass
    import maglev_core.analysis  # noqa: F401 - the ~4 s import, here and once

    pickle.dump(("ready", None, None, None), proto_out)
    proto_out.flush()
    while True:
        try:
            job_id, kind, values = pickle.load(proto_in)
        except EOFError:
            return 0
        try:
            reply = (job_id, kind, run_job(kind, values), None)
        except Exception:  # noqa: BLE001 - reported in the page
            reply = (job_id, kind, None, traceback.format_exc(limit=4))
        pickle.dump(reply, proto_out)
        proto_out.flush()


if __name__ == "__main__":
    sys.exit(main())
