"""The standards report's content (``maglev report``; docs/report.md lists every key): per control
axis the ISO 14839-3 sensitivity peak and zone, gain and phase margins, the k_g and repetitive
control speed ranges, the closed-loop modes with their API 617 separation margins from the
running speed and its harmonics (the rotor's Campbell diagram), the unbalance response through
speed against API 617's allowable vibration, and the papers' claims against the simulation.

Every number is computed by the analysis ``maglev analyze`` prints and the dashboard shows —
this module only calls it and compares with the limits of :mod:`.standards`:

* bearing margins: :func:`maglev_core.analysis.bearing.margins.margins` (``analyze``'s
  ``margins``); ranges: ``analysis.bearing.report.stable_ranges`` and
  ``analysis.bearing.speed_sweep.sweep`` (``analyze``'s ``ranges`` and ``rc_stable_speed_hz``);
  modes and the 1× orbit through speed: the dashboard verdict's
  :class:`~maglev_core.analysis.bearing.verdict.SampledLoop` (its ``poles0`` and
  :func:`~maglev_core.analysis.bearing.verdict.orbit_harmonics_um`, the clearance line of the
  stability panel);
* rotor: ``analysis.rotor.campbell`` (the Campbell diagram of ``analyze`` and the dashboard's
  panel) and ``analysis.rotor.response.one_x``;
* table: ``analysis.table.report.axis_report`` per axis (``analyze``'s ``axes``);
* claims: the scenario report (``maglev simulate --json``) through :mod:`.claims`.
"""

from __future__ import annotations

import math
import time
from typing import Any, Callable, Mapping

import numpy as np

from . import claims, standards

#: harmonics of the running speed the modes are separated from
ORDERS = (1, 2, 3)
#: oscillatory modes below this (Hz) are not listed (a real pole's round-off imaginary part)
MIN_MODE_HZ = 0.5
#: speed step of the unbalance-response sweep, Hz
SWEEP_STEP_HZ = 5.0


def _mode_rows(modes: list[dict], speed_hz: float) -> list[dict]:
    """API 617 separation of each oscillatory mode ``{"f_hz", "zeta", …}`` from h × ``speed_hz``."""
    rows = []
    for m in modes:
        f, zeta = float(m["f_hz"]), float(m["zeta"])
        af = standards.amplification_factor(zeta)
        req = standards.required_separation_pct(af)
        seps = {f"{h}x": standards.separation_pct(f, h * speed_hz) for h in ORDERS} if speed_hz > 0 else {}
        nearest = min(seps.values()) if seps else None
        rows.append({**m, "amplification_factor": af if math.isfinite(af) else None,
                     "required_separation_pct": req, "separation_pct": seps,
                     "nearest_separation_pct": nearest,
                     "meets_api_617": None if nearest is None else bool(zeta > 0 and nearest >= req)})
    return rows


def _speeds(v: Mapping[str, Any], space) -> np.ndarray:
    p = space["speed_hz"]
    lo = max(float(p.low), SWEEP_STEP_HZ)
    return np.unique(np.append(np.arange(lo, float(p.high) + 1e-9, SWEEP_STEP_HZ), float(v["speed_hz"])))


def _vibration(speeds, pp_um: list, stable: list, v: Mapping[str, Any], what: str) -> dict:
    """The unbalance-response section: p-p through speed against A_vl and 75 % of the clearance."""
    clear = standards.clearance_limit_um(v["clearance_um"])
    avl = [standards.allowable_vibration_um(s) for s in speeds]
    at = int(np.argmin(np.abs(np.asarray(speeds) - float(v["speed_hz"]))))
    ok = [None if p is None else bool(p < a and p < clear) for p, a in zip(pp_um, avl)]
    checked = [o for o in ok if o is not None]
    return {"response": what, "speeds_hz": [float(s) for s in speeds], "pp_um": pp_um, "stable": stable,
            "allowable_um": avl, "allowable_note": "A_vl at each speed with N = that speed in rpm (as if it were "
                                                    "the maximum continuous speed)",
            "clearance_limit_um": clear, "diametral_clearance_um": 2.0 * float(v["clearance_um"]),
            "within_limits": ok, "all_within_limits": bool(checked and all(checked)),
            "at_set_speed": {"speed_hz": float(speeds[at]), "pp_um": pp_um[at], "allowable_um": avl[at],
                             "within_limits": ok[at]}}


# ------------------------------------------------------------------------------ bearing
def _bearing(v: dict, say: Callable[[str], None]) -> dict:
    from ..analysis.bearing import margins, speed_sweep
    from ..analysis.bearing import report as analysis_report
    from ..analysis.bearing.verdict import SampledLoop, orbit_harmonics_um, stable_as_simulated, verdict
    from ..analysis.common import mode_table
    from ..bearing.params import SPACE

    say("margins and ISO 14839-3 zone")
    m = margins.margins(v, sampled=True)
    level = verdict(v, forecast=False, pole=False)["level"]
    if level == "unstable":      # margins and zone describe a stable loop only (as the Bode / ISO view says)
        m = {**m, "meaningful": False, "why": "the loop as simulated is unstable (the verdict): its margins and "
                                             "ISO zone do not describe it"}
    else:
        m = {**m, "meaningful": True, "why": None}
    axes = [{"axis": "x", **m},
            {"axis": "y", **m, "note": "identical to x: the model's axes are symmetric (gravity at 45° to both, "
                                      "Xu 2017 eq. 1-2), so one axis is analysed"}]
    rng = analysis_report.stable_ranges(v)
    say("RC speed sweep")
    sweep = speed_sweep.sweep(v)
    say("modes and unbalance response through speed")
    lp = SampledLoop(v)
    speed = float(v["speed_hz"])
    modes = [r for r in mode_table(lp.poles0, lp.dt) if r["f_hz"] > MIN_MODE_HZ]
    speeds = _speeds(v, SPACE)
    pp, stable, pp_all = [], [], []
    for s in speeds:
        lp.set_speed(float(s))
        ok = stable_as_simulated(lp)
        stable.append(bool(ok))
        if ok:
            harm = orbit_harmonics_um(lp)
            pp.append(2.0 * harm[0]["radius_um"])
            pp_all.append(2.0 * sum(h["radius_um"] for h in harm))
        else:
            pp.append(None)
            pp_all.append(None)
    vib = _vibration(speeds, pp, stable, v, "1× orbit diameter (unbalance, eq. 1-2, and 1× sensor runout, eq. 3) "
                                            "of the sampled closed loop as simulated, RC retuned at every speed")
    vib["pp_all_harmonics_um"] = pp_all
    return {
        "axes": axes,
        "ranges": {"kg": rng["kg"], "krc": rng["krc"], "rc_stable_speed_hz": sweep["bands_hz"]},
        "modes": {"loop": lp.name.replace(" + RC", "") + " (without RC: its internal model puts poles on the "
                                                          "harmonics by design)",
                  "speed_hz": speed, "orders": list(ORDERS), "rows": _mode_rows(modes, speed),
                  "rc_unstable_speeds_hz": _gaps(sweep["bands_hz"], SPACE["speed_hz"]) if v["enable_rc"] else []},
        "unbalance_response": vib,
        "verdict": verdict(v, forecast=False),
    }


def _gaps(bands: list, p) -> list[list[float]]:
    """The speeds of ``p``'s range outside ``bands``."""
    out, lo = [], float(p.low)
    for a, b in sorted(bands):
        if a > lo:
            out.append([lo, float(a)])
        lo = max(lo, float(b))
    if lo < float(p.high):
        out.append([lo, float(p.high)])
    return out


# ------------------------------------------------------------------------------ rotor
def _rotor(v: dict, say: Callable[[str], None]) -> dict:
    from ..analysis.rotor import campbell, response
    from ..rotor.params import SPACE

    say("Campbell diagram (31 speeds, blocks as switched)")
    camp = campbell.campbell(v)
    speed = float(v["speed_hz"])
    row = campbell.modes_at(v, speed)
    modes = [{"f_hz": md["freq_hz"], "zeta": md["damping"], "shape": md["shape"], "whirl": md["whirl"],
              "source": md["source"]} for md in row["modes"] if md["freq_hz"] > MIN_MODE_HZ]
    bands = campbell.rc_speed_bands(v) if bool(v["enable_rc"]) else []
    band = next(((a, b) for a, b in bands if a <= speed <= b), None)
    say("1× response through speed")
    speeds = _speeds(v, SPACE)
    pp, stable = [], []
    for s in speeds:
        rc = band is not None and band[0] <= s <= band[1]
        r = response.one_x(v, float(s), rc=rc)
        amp = max(r[f"{c}_um"] for c in response.CHANNELS)
        good = bool(np.isfinite(amp))
        stable.append(good)
        pp.append(2.0 * amp if good else None)
    vib = _vibration(speeds, pp, stable, v, "largest 1× amplitude × 2 at the bearing planes (static and couple "
                                            "unbalance, 1× runout) of the sampled 4-DOF loop; RC on inside the "
                                            "stable band that holds the set speed")
    return {
        "axes": [],
        "axes_note": ("the 4-DOF loop's sensitivity per channel is not computed (`maglev analyze xu2017-rotor` has "
                      "none); each channel runs the bearing's controller, whose ISO zone `maglev report xu2017` gives"),
        "ranges": {"rc_stable_speed_hz": bands,
                   "stability_boundary_hz": campbell.stability_boundary_hz(v)},
        "modes": {"loop": row.get("blocks", campbell.blocks_label(v)), "speed_hz": speed, "orders": list(ORDERS),
                  "rows": _mode_rows(modes, speed), "rc_unstable_speeds_hz": camp["unstable_stretches_hz"]},
        "campbell": camp,
        "unbalance_response": vib,
    }


# ------------------------------------------------------------------------------ table
def _table(v: dict, say: Callable[[str], None]) -> dict:
    from ..analysis.table.loops import AXES
    from ..analysis.table.report import axis_report

    axes, rng = [], {}
    for j, axis in enumerate(AXES):
        say(f"axis {axis}: margins and ranges")
        a = axis_report(v, j)
        axes.append({"axis": axis, **a["margins"], "stable": a["stable"], "meaningful": bool(a["stable"]),
                     "why": None if a["stable"] else "the axis' sampled loop is unstable: its margins and ISO zone "
                                                     "do not describe it"})
        rng[axis] = {"kp_range_sampled": a["kp_range_sampled"], "kd_range_sampled": a["kd_range_sampled"]}
    return {"axes": axes, "ranges": rng, "modes": None, "unbalance_response": None,
            "note": "a table, not a rotor: no running speed, so no Campbell diagram or unbalance response"}


SECTIONS = {"bearing": _bearing, "rotor": _rotor, "table": _table}
#: the preset with the paper's values of each system (the claims are the paper's for them)
REFERENCE_PRESET = {"bearing": "xu2017", "rotor": "xu2017-rotor", "table": "hu2009"}


def build(system: str, values: Mapping[str, Any], progress: Callable[[str], None] | None = None) -> dict:
    """The report of ``system`` at ``values`` (JSON-ready apart from NumPy scalars and inf)."""
    from ..analysis import common
    from ..params import ParamError
    from ..presets import load_preset
    from ..systems import get_system

    if system not in SECTIONS:
        raise ParamError(f"no standards report for system {system!r}")
    t0 = time.monotonic()
    say = progress or (lambda _stage: None)
    saved, common.PROGRESS = common.PROGRESS, say       # the analysis' own stages too
    try:
        v = dict(values)
        out: dict[str, Any] = {"standards": {"iso_14839_3": standards.ISO_14839_3, "api_617": standards.API_617}}
        out.update(SECTIONS[system](v, say))
        say("the paper's scenario (claims)")
        _, scenario = get_system(system).run_scenario(v)
        out["claims"] = claims.table(system, scenario, out.get("ranges", {}), v)
        paper = load_preset(REFERENCE_PRESET[system]).values
        out["at_paper_values"] = all(v.get(k) == x for k, x in paper.items())
        out["scenario"] = {k: scenario[k] for k in ("stable", "touchdown", "saturated") if k in scenario}
    finally:
        common.PROGRESS = saved
    out["compute_s"] = time.monotonic() - t0
    return out
