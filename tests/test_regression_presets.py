"""Regression fixtures: every shipped preset's traces and linear analysis, recorded before the
controller-chain refactor (issue 9), must be reproduced — traces to 1e-12, analysis to 1e-9.

Record (only when a change of behaviour is intended, and say so in the commit):
``python tests/test_regression_presets.py --record``. Durations are short but include each
scenario's events (the bearing's C_g/RC switch-on at 0.1 s, the table's step and push, the
touchdown of ``xu2017-kg-too-high``), so the fixtures stay small (tests/data/regression_*).
"""

from __future__ import annotations

import json
import math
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


def _close(a, b, rtol: float, path: str = "") -> list[str]:
    """Differences between two JSON-like trees (numbers within rtol, relative to max(1, |b|))."""
    if isinstance(b, dict):
        if not isinstance(a, dict) or set(a) != set(b):
            return [f"{path}: keys {sorted(a) if isinstance(a, dict) else type(a)} != {sorted(b)}"]
        return [d for k in b for d in _close(a[k], b[k], rtol, f"{path}.{k}")]
    if isinstance(b, list):
        if not isinstance(a, list) or len(a) != len(b):
            return [f"{path}: {a!r} != {b!r}"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in _close(x, y, rtol, f"{path}[{i}]")]
    if isinstance(b, bool) or not isinstance(b, (int, float)):
        return [] if a == b else [f"{path}: {a!r} != {b!r}"]
    if not isinstance(a, (int, float)) or isinstance(a, bool):
        return [f"{path}: {a!r} != {b!r}"]
    if math.isnan(b):
        return [] if math.isnan(a) else [f"{path}: {a!r} != nan"]
    if math.isinf(b) or math.isinf(a):
        return [] if a == b else [f"{path}: {a!r} != {b!r}"]
    return [] if abs(a - b) <= rtol * max(1.0, abs(b)) else [f"{path}: {a!r} != {b!r}"]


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
    assert _close(_json(report), saved, 1e-9) == []


@pytest.mark.parametrize("name", sorted(SHORT))
def test_analysis_matches_recording(name):
    saved = json.loads(REPORTS.read_text())["analysis"][name]
    assert _close(_json(_analysis(name)), saved, 1e-9) == []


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
