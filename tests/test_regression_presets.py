"""Regression fixtures: every shipped preset's traces and linear analysis, as recorded, must be
reproduced — traces to 1e-12, the analysis within the tolerance of each quantity's computation
(:data:`TOLERANCES`).

The simulation is deterministic arithmetic (the same numba kernel, the same operations in the
same order), so its traces are compared to 1e-12 on every machine. The analysis is not: its
eigenvalues, root-finding and frequency responses run through LAPACK and scipy, whose results
differ in the last digits between library versions and CPU kernels. Each quantity is compared
within the accuracy it is computed to — not tighter (a newcomer's newer LAPACK must pass), and
far below what a real change moves (:func:`test_tolerances_catch_a_pole_moving_by_1e_4` proves
that a 1e-4 relative move of a pole fails the comparison).

Record (only when a change of behaviour is intended, and say so in the commit):
``python tests/test_regression_presets.py --record``. Durations are short but include each
scenario's events (the bearing's C_g/RC switch-on at 0.1 s, the table's step and push, the
touchdown of ``xu2017-kg-too-high``), so the fixtures stay small (tests/data/regression_*).
"""

from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from maglev_core.analysis import analyze
from maglev_core.presets import load_preset, preset_names
from maglev_core.systems import get_system

DATA = Path(__file__).parent / "data"
TRACES = DATA / "regression_traces.npz"
REPORTS = DATA / "regression_reports.json"

#: preset -> overrides that shorten the run but keep its events
SHORT = {
    "xu2017": {"duration_s": 0.14},
    "xu2017-pid-only": {"duration_s": 0.14},
    "xu2017-kg-too-high": {"duration_s": 0.24},      # touchdown near 0.21 s
    "hu2009": {"duration_s": 0.16, "push_time_s": 0.1},
    "hu2009-pid": {"duration_s": 0.16, "push_time_s": 0.1},
    "hu2009-mismatch": {"duration_s": 0.16, "push_time_s": 0.1},
    "xu2017-rotor": {"duration_s": 0.14},                # recorded when it was added (issue 12)
}


def _values(name: str) -> tuple[str, dict]:
    p = load_preset(name)
    return p.system, {**p.values, **SHORT[name]}


def _run(name: str):
    system, v = _values(name)
    return get_system(system).run_scenario(v)


def _analysis(name: str) -> dict:
    p = load_preset(name)
    return analyze(p.system, p.values)


#: (pattern on the quantity's path, relative tolerance, why). The first match counts; a number is
#: within tolerance when |a − b| ≤ rtol · max(1, |b|) (so values below 1 in their unit are
#: compared absolutely: a real pole's Im s = 0, ζ = 1). Worst differences measured between
#: numpy 2.4.6 / scipy 1.17.1 and the versions of the first recording are quoted.
TOLERANCES: tuple[tuple[str, float, str], ...] = (
    (r"\.(s_real|s_imag|f_hz|wn_rad_s|zeta|z_abs|growth_per_s|freq_hz|damping|max_abs_z|max_real_\w+)$"
     r"|open_loop_poles", 1e-6,
     "eigenvalues (LAPACK's QR iteration): backward stable, forward error ≈ κ·ε with eigenvalue "
     "condition numbers κ up to ~1e7 for the slow, clustered poles of a loop sampled at 10–20 kHz "
     "(|z| ≈ 0.996–0.9999); measured across versions: 1.6e-8 (the table's sampled heave/pitch pole)"),
    (r"kg_high_continuous_error_pct", 2e-2,
     "a percentage (100 × a relative difference) of a range edge: the edges' 2e-4 in percentage points"),
    (r"^\.ranges\.|_range_sampled|stable_speed_hz|stable_bands_hz|stability_boundary_hz", 2e-4,
     "stability-range edges are found by brentq / bisection to a stated tolerance (xtol 1e-6 … 1e-4 "
     "relative in analysis/bearing/ranges.py, verdict.py, table/report.py; speed edges to 0.1–0.25 Hz "
     "of ≥ 65 Hz): two versions may stop at different points inside it (measured: 2.4e-7 for the "
     "k_rc edge with a 1-sample delay). An edge at 0 reads 0 (analysis/common.stable_interval)"),
    (r"margins|attenuation|regeneration|sensitivity_peak|clearance\.", 1e-6,
     "frequency responses evaluated on a grid (a well-conditioned evaluation, ~1e-12) and the "
     "margins interpolated on it; 1e-6 leaves room for a grid point chosen by a comparison"),
)
#: (pattern, why) of quantities not compared at all
UNCOMPARED: tuple[tuple[str, str], ...] = (
    (r"\.track$",
     "a mode's track id across speeds (analysis/rotor/campbell.track_modes): where two modes of one "
     "shape and whirl run 0.4 Hz apart (the backward conical pair near 267 Hz on the steel rotor), "
     "which continues which track is decided by a MAC difference at round-off level, and numpy "
     "1.26 / scipy 1.11 swap the two ids there. The number of tracks ('tracks') and every mode's "
     "label are compared; the tracking itself is tested in tests/test_rotor_failing_mode.py"),
)
#: everything else: closed forms (inertia, equivalent bearing, delay in samples), echoed parameters
#: and grid points — the same arithmetic on every machine
DEFAULT_RTOL = 1e-9


def tolerance(path: str) -> float:
    """The relative tolerance of the quantity at ``path`` (:data:`TOLERANCES`)."""
    return next((rtol for pattern, rtol, _ in TOLERANCES if re.search(pattern, path)), DEFAULT_RTOL)


def _close(a, b, rtol=None, path: str = "") -> list[str]:
    """Differences between two JSON-like trees: numbers within ``rtol`` (relative to max(1, |b|);
    None: each quantity's :func:`tolerance`), everything else equal."""
    if isinstance(b, dict):
        if not isinstance(a, dict) or set(a) != set(b):
            return [f"{path}: keys {sorted(a) if isinstance(a, dict) else type(a)} != {sorted(b)}"]
        return [d for k in b for d in _close(a[k], b[k], rtol, f"{path}.{k}")]
    if isinstance(b, list):
        if not isinstance(a, list) or len(a) != len(b):
            return [f"{path}: {a!r} != {b!r}"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in _close(x, y, rtol, f"{path}[{i}]")]
    if any(re.search(pattern, path) for pattern, _ in UNCOMPARED):
        return []
    if isinstance(b, bool) or not isinstance(b, (int, float)):
        return [] if a == b else [f"{path}: {a!r} != {b!r}"]
    if not isinstance(a, (int, float)) or isinstance(a, bool):
        return [f"{path}: {a!r} != {b!r}"]
    if math.isnan(b):
        return [] if math.isnan(a) else [f"{path}: {a!r} != nan"]
    if math.isinf(b) or math.isinf(a):
        return [] if a == b else [f"{path}: {a!r} != {b!r}"]
    tol = tolerance(path) if rtol is None else rtol
    return [] if abs(a - b) <= tol * max(1.0, abs(b)) else [f"{path}: {a!r} != {b!r}"]


def _json(obj):
    return json.loads(json.dumps(obj, default=float))


def test_fixtures_cover_every_preset():
    assert sorted(SHORT) == preset_names()


@pytest.mark.parametrize("name", sorted(SHORT))
def test_traces_match_recording(name):
    traces, report = _run(name)
    rec = np.load(TRACES)
    keys = sorted(k.split("/", 1)[1] for k in rec.files if k.startswith(name + "/"))
    assert keys == sorted(traces)
    for k in keys:
        ref = rec[f"{name}/{k}"]
        assert traces[k].shape == ref.shape, k
        np.testing.assert_allclose(traces[k], ref, rtol=1e-12, atol=1e-12 * max(1.0, float(np.max(np.abs(ref)))),
                                   err_msg=f"{name}: {k}")
    saved = json.loads(REPORTS.read_text())["scenario"][name]
    assert _close(_json(report), saved) == []     # its verdict part is linear algebra: the policy applies


@pytest.mark.parametrize("name", sorted(SHORT))
def test_analysis_matches_recording(name):
    saved = json.loads(REPORTS.read_text())["analysis"][name]
    assert _close(_json(_analysis(name)), saved) == []


def test_tolerances_catch_a_pole_moving_by_1e_4():
    """The policy is not so loose that a real change passes: 4e-4 more rotor mass moves the
    bearing's poles by ~2e-4 relative (ω ∝ 1/√m), and the comparison reports them."""
    p = load_preset("xu2017")
    saved = json.loads(REPORTS.read_text())["analysis"]["xu2017"]
    moved = _json(analyze(p.system, {**p.values, "mass_kg": p.values["mass_kg"] * (1 + 4e-4)}))
    before = saved["poles"]["pid"]["sampled"][1]["wn_rad_s"]
    after = moved["poles"]["pid"]["sampled"][1]["wn_rad_s"]
    assert 1e-4 <= abs(after / before - 1) <= 3e-4          # the premise: the pole moved by ~1e-4 … 3e-4
    diffs = _close(moved, saved)
    assert any(".poles.pid.sampled[1].wn_rad_s" in d for d in diffs), diffs


def test_tolerance_policy_names_its_classes():
    assert tolerance(".poles.pid.sampled[1].wn_rad_s") == 1e-6
    assert tolerance(".ranges.kg.sampled[1]") == 2e-4
    assert tolerance(".margins.gain_db") == 1e-6
    assert tolerance(".inertia.polar_kg_m2") == DEFAULT_RTOL
    assert tolerance(".campbell.rows[3].modes[2].whirl") == DEFAULT_RTOL   # labels are compared equal


def record() -> None:
    DATA.mkdir(exist_ok=True)
    arrays, reports = {}, {"scenario": {}, "analysis": {}}
    for name in sorted(SHORT):
        traces, report = _run(name)
        arrays.update({f"{name}/{k}": v for k, v in traces.items()})
        reports["scenario"][name] = _json(report)
        reports["analysis"][name] = _json(_analysis(name))
    np.savez_compressed(TRACES, **arrays)
    REPORTS.write_text(json.dumps(reports, indent=1, sort_keys=True) + "\n")
    print(f"wrote {TRACES} ({TRACES.stat().st_size} B) and {REPORTS} ({REPORTS.stat().st_size} B)")


if __name__ == "__main__":
    if sys.argv[1:] != ["--record"]:
        sys.exit("usage: python tests/test_regression_presets.py --record")
    record()
