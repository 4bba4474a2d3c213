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
``(job_id, kind, result | None, error_text | None)``. ``kind`` is one of :data:`JOBS`, or
``"report"`` (the standards report on demand, :func:`standards_report`), which sends
``(job_id, "progress", stage, None)`` messages before its reply.
"""

from __future__ import annotations

import math
import os
import pickle
import signal
import sys
import traceback
from typing import Any, Mapping

#: the stable range along a slider (issue 21), one job per parameter: "track:kp" (bearing),
#: "table_track:kp_z"; k_g's is the "kg_range" job's interval, the whole rotor's speed the
#: "campbell" job's stable stretches. Names as in the analysis' TRACKED.
BEARING_TRACKED = ("kp", "ki", "kd", "krc", "omega_L_rad_s", "speed_hz")
TABLE_TRACKED = tuple(f"k{t}_{axis}" for axis in ("z", "roll", "pitch") for t in "pid")
TRACK_KIND = {"bearing": "track:", "table": "table_track:"}


def track_kind(system: str, name: str) -> str | None:
    """The job whose result marks ``name``'s slider of ``system`` (None: no stable range there)."""
    if system == "bearing" and name == "kg":
        return "kg_range"
    if system == "rotor" and name == "speed_hz":
        return "campbell"        # its unstable stretches on the speed grid (app/campbell_job.py)
    tracked = {"bearing": BEARING_TRACKED, "table": TABLE_TRACKED}.get(system, ())
    return TRACK_KIND[system] + name if name in tracked else None


#: jobs per machine, in the order the worker runs them (fast first)
JOBS = {"bearing": ("badge", "bode", "locus", "kg_range", *(TRACK_KIND["bearing"] + n for n in BEARING_TRACKED),
                    "bands"),
        "table": ("table_badge", *(TRACK_KIND["table"] + n for n in TABLE_TRACKED)),
        "rotor": ("campbell",)}


def _depends_on(kind: str) -> frozenset | None:
    """Names of the Params a bearing job reads, from the blocks chain.py declares (None: all)."""
    from maglev_core.bearing import chain

    if kind == "campbell":     # the whole rotor (app/campbell_job.py)
        from .campbell_job import loop_params

        return loop_params()
    if kind.startswith(TRACK_KIND["bearing"]):    # a gain's own value does not move its range
        return chain.linear_params(without_params=(kind.removeprefix(TRACK_KIND["bearing"]),))
    if kind.startswith(TRACK_KIND["table"]):
        return None
    return {"badge": chain.linear_params(), "bode": chain.linear_params(),
            "locus": chain.linear_params(),         # the loop as simulated (with RC when on; issue 8)
            "bands": chain.linear_params(without_params=("speed_hz",)),    # sweeps the speed itself
            "kg_range": chain.linear_params(without_params=("kg",))}.get(kind)


def cache_key(kind: str, values: Mapping[str, Any]) -> tuple:
    """The values a job depends on (a result is reused while they are unchanged)."""
    keep = _depends_on(kind)
    return (kind,) + tuple(sorted((k, v) for k, v in values.items() if keep is None or k in keep))


# ------------------------------------------------------------------------------ the jobs
#: the full loop's locus is drawn by eigenvalues up to this many states (RC's delay line
#: grows as 1/speed: 108 states at 200 Hz, ~520 at 40 Hz); beyond, the caption says so
LOCUS_MAX_STATES = 260


def bearing_badge(v: Mapping[str, Any]) -> dict:
    """The one verdict (``analysis.bearing.verdict``) for the loop as simulated, with its
    clearance margin and the forecast of a switch-on, packed for the badge."""
    from maglev_core.analysis.bearing.verdict import verdict

    r = verdict(v, live=True)      # in the dashboard a switch-on is a user's (ramped) tick
    pole = r["pole"] or {}
    return {"level": r["level"], "detail": r["reason"], "loop": r["loop"], "expect": r["expect"],
            "warning": r["warning"], "note": r.get("note"),
            "clearance": r["clearance"]["text"] if r["clearance"] else None,
            "forecast": r["forecast"]["text"] if r["forecast"] else None,
            "worst_pole_hz": pole.get("f_hz"), "growth_per_s": pole.get("growth_per_s"),
            "sensitivity_peak_db": r["sensitivity_peak_db"], "iso_zone": r["iso_zone"],
            "unstable_poles": r["unstable_poles"]}


def bearing_locus(v: Mapping[str, Any]) -> dict:
    """k_g root locus of the loop as simulated (PID + C_g, and RC with its delay line when RC is
    on), sampled as the kernel runs, and a picture of it. The closed-loop matrix is affine in
    k_g, so it is built twice and its eigenvalues taken per gain. Whether the current k_g is
    inside comes from the verdict's count, so caption and badge cannot disagree."""
    import numpy as np

    from maglev_core.analysis.bearing import loops
    from maglev_core.analysis.bearing.verdict import SampledLoop, effective_switches
    from maglev_core.analysis.common import to_s_plane

    kg_now = float(v["kg"])
    _, rc = effective_switches(v)
    lp = SampledLoop(v, cg=True, rc=rc)      # the loop as simulated, C_g on (k_g acts through it)
    name, on = lp.name, lp.enabled           # every enabled block of the chain: the notch too
    n = lp.states
    current_stable = lp.count_outside(1.0) == 0
    out = {"model": name, "current_kg": kg_now, "current_stable": bool(current_stable), "states": n,
           "drawn": n <= LOCUS_MAX_STATES}
    if not out["drawn"]:
        out.update(kg=[], current_poles=[], unstable_from_kg=None, image=render_message(
            f"locus not drawn: {name} has {n} states\n(the RC delay line at {v['speed_hz']:g} Hz);\n"
            "the verdict and the k_g range still hold"))
        return out
    l1 = loops.sampled_loop(v, on, kg=1.0)
    a1 = np.asarray(loops.sampled_loop(v, on, kg=2.0).sys.A) - np.asarray(l1.sys.A)
    a0 = np.asarray(l1.sys.A) - a1
    dt = l1.dt
    gains = np.unique(np.concatenate([np.linspace(0.0, max(1500.0, 1.2 * kg_now), 201 if not rc else 61),
                                      [kg_now]]))

    def poles(g):
        p = np.linalg.eigvals(a0 + g * a1)
        if rc:
            p, _ = loops.split_dc_mode(p, True)
        return p

    zs = [poles(g) for g in gains]
    stable = np.array([np.max(np.abs(z)) <= 1.0 for z in zs])
    s = [np.sort_complex(to_s_plane(z, dt)) for z in zs]
    width = max(len(x) for x in s)
    re = np.full((len(s), width), np.nan)
    im = np.full((len(s), width), np.nan)
    for j, x in enumerate(s):
        re[j, :len(x)], im[j, :len(x)] = x.real, x.imag
    cur = s[int(np.flatnonzero(gains == kg_now)[0])]
    unstable = np.flatnonzero(~stable & (gains > 0))
    out.update(kg=gains.tolist(), current_poles=[[float(p.real), float(p.imag)] for p in cur],
               unstable_from_kg=float(gains[unstable[0]]) if unstable.size else None,
               image=render_locus(gains, re, im, stable, kg_now, out_current(cur), name))
    return out


def out_current(cur) -> list:
    return [[float(p.real), float(p.imag)] for p in cur]


def bearing_kg_range(v: Mapping[str, Any]) -> dict:
    """Stable range of k_g for the loop as simulated, by the verdict's count (bisected)."""
    from maglev_core.analysis.bearing.verdict import kg_range

    return kg_range(v)


def bearing_bands(v: Mapping[str, Any]) -> dict:
    """Rotor speeds at which the loop with RC on is stable, by the verdict's count."""
    from maglev_core.analysis.bearing.verdict import rc_speed_bands

    s = rc_speed_bands(v)
    return {"bands_hz": s["bands_hz"], "krc": float(v["krc"]), "enable_rc": bool(v["enable_rc"]),
            "why": s.get("why")}


def table_badge(v: Mapping[str, Any]) -> dict:
    from maglev_core.analysis.table.badge import table_badge as badge

    return badge(v)


def bearing_bode(v: Mapping[str, Any]) -> dict:
    """Open-loop Bode, |S| and margins for the "Bode / ISO" view (analysis/bode.py)."""
    from maglev_core.analysis.bearing.bode import bode_view

    return bode_view(v)


def rotor_campbell(v: Mapping[str, Any]) -> dict:
    """The whole rotor's live Campbell diagram (app/campbell_job.py)."""
    from .campbell_job import rotor_campbell as job

    return job(v)


RUNNERS = {"badge": bearing_badge, "bode": bearing_bode, "locus": bearing_locus, "bands": bearing_bands, "kg_range": bearing_kg_range,
           "table_badge": table_badge, "campbell": rotor_campbell}


def render_message(text: str) -> Any:
    """A small image carrying a message (where no locus is drawn)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(4.0, 3.0), dpi=90)
    try:
        ax.axis("off")
        ax.text(0.5, 0.5, text, ha="center", va="center", fontsize=8, wrap=True)
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()
    finally:
        plt.close(fig)


def render_locus(kg, re, im, stable, kg_now: float, current_poles, name: str = "PID + C_g") -> Any:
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
        ax.set_title(f"k_g root locus ({name}, sampled)", fontsize=9)
        ax.legend(fontsize=7, loc="lower left", markerscale=2)
        ax.tick_params(labelsize=7)
        fig.tight_layout()
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy()
    finally:
        plt.close(fig)


def bearing_track(v: Mapping[str, Any], name: str) -> dict:
    """Stable bands along one slider of the bearing, by the verdict's count (issue 21)."""
    from maglev_core.analysis.bearing.verdict import track_range

    return track_range(v, name)


def table_track(v: Mapping[str, Any], name: str) -> dict:
    """Stable bands along one gain's slider of the table, by its badge's boundary (issue 21)."""
    from maglev_core.analysis.table.badge import track_range

    return track_range(v, name)


TRACK_RUNNERS = {TRACK_KIND["bearing"]: bearing_track, TRACK_KIND["table"]: table_track}


def standards_report(args: tuple, progress) -> bytes:
    """``maglev report``'s HTML (:mod:`maglev_core.report`) for the dashboard's *report* button:
    ``args`` = (system, values, preset name, overrides); ``progress(stage)`` reports each stage."""
    from maglev_core import report

    system, values, preset, overrides = args
    rep = report.report_dict(preset, system, values, overrides, progress=progress)
    return report.render(rep, "html", progress=progress)


def run_job(kind: str, values: Mapping[str, Any], progress=None) -> Any:
    if kind == "report":
        return standards_report(values, progress or (lambda _stage: None))
    for prefix, runner in TRACK_RUNNERS.items():
        if kind.startswith(prefix):
            return runner(values, kind.removeprefix(prefix))
    return RUNNERS[kind](values)


# ------------------------------------------------------------------------------ the child
def main() -> int:
    """Serve jobs on stdin/stdout until stdin closes."""
    # Ctrl-C in a terminal reaches the whole process group: the dashboard ends its children
    # itself (and stdin closes if it dies), so a child prints no KeyboardInterrupt traceback
    signal.signal(signal.SIGINT, signal.SIG_IGN)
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
        def progress(stage: str, job_id=job_id) -> None:     # a long job's stages (the report's)
            pickle.dump((job_id, "progress", stage, None), proto_out)
            proto_out.flush()

        try:
            reply = (job_id, kind, run_job(kind, values, progress), None)
        except Exception:  # noqa: BLE001 - reported in the page
            reply = (job_id, kind, None, traceback.format_exc(limit=4))
        pickle.dump(reply, proto_out)
        proto_out.flush()


if __name__ == "__main__":
    sys.exit(main())
