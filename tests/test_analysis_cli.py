"""`maglev analyze`: JSON keys, the verdict against the eigenvalues, the locus, bad input (one line, exit 2)."""

import json

import numpy as np
import pytest

from maglev_core.analysis import analyze, kg_root_locus
from maglev_core.analysis.bearing.verdict import full_eigenvalue_count, linear_verdict
from maglev_core.cli import main
from maglev_core.params import ParamError


def test_analyze_json_has_the_required_keys(capsys, xu2017):
    assert main(["analyze", "xu2017", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["preset"] == "xu2017" and out["stable"] is True
    assert out["poles"]["pid_cg"]["continuous_ideal"]
    for key in ("kg", "krc"):
        for model in ("continuous", "sampled", "sampled_delay"):
            lo, hi = out["ranges"][key][model]
            assert lo < hi
    assert out["ranges"]["kg"]["sampled"][0] < xu2017["kg"] < out["ranges"]["kg"]["sampled"][1]
    for key in ("gain_db", "phase_deg", "sensitivity_peak_db"):
        assert isinstance(out["margins"][key], float)
    assert out["margins"]["iso_zone"] in "ABCD"
    bands = out["rc_stable_speed_hz"]
    assert bands and all(lo <= hi for lo, hi in bands)
    assert any(lo <= xu2017["speed_hz"] <= hi for lo, hi in bands)
    mx = out["attenuation"]["mx_at_harmonics_sampled"]
    assert [h["order"] for h in mx] == [1, 2, 3, 4, 5]
    assert mx[0]["abs"] < 0.1 and mx[0]["abs"] < mx[4]["abs"] < 1.0


def test_verdict_levels_match_the_eigenvalues(xu2017):
    """The one verdict (the dashboard's badge) against an independent oracle: the eigenvalues
    of python-control's full sampled loop as simulated (the RC delay line as states)."""
    for change, level in (({}, "stable"), ({"krc": 2.5}, "unstable"),
                          ({"enable_cg": False}, "stable")):     # the lift-off logic holds RC off
        v = {**xu2017, **change}
        r = linear_verdict(v)
        assert r["level"] == level, (change, r["reason"])
        assert (full_eigenvalue_count(v) > 0) == (level == "unstable"), change
    assert "Hz" in linear_verdict({**xu2017, "krc": 2.5})["reason"]
    ramp = linear_verdict({**xu2017, "enable_cg": False, "liftoff_logic": False})    # RC alone: DC ramps
    assert ramp["level"] == "unstable" and "ramps" in ramp["reason"]


def test_kg_root_locus_marks_current_kg(xu2017):
    loc = kg_root_locus(xu2017)
    assert loc["current_kg"] == xu2017["kg"]
    assert np.max(np.asarray(loc["current_poles"])[:, 0]) < 0
    assert 900 < loc["unstable_from_kg"] < 960


def test_bad_input():
    with pytest.raises(ParamError):
        analyze("nosuchsystem", {})


@pytest.mark.parametrize("argv", [
    ["analyze", "nosuchpreset"],
    ["analyze", "xu2017", "--set", "kg=abc"],
    ["analyze", "xu2017", "--set", "kg=-5"],
    ["analyze", "xu2017", "--set", "nosuchparam=1"],
])
def test_cli_errors_are_one_line_exit_2(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("maglev: error:") and err.count("\n") == 1


def test_plots_dir_that_is_a_file(tmp_path, capsys):
    f = tmp_path / "file.png"
    f.write_text("x")
    assert main(["analyze", "xu2017", "--plots", str(f)]) == 2
    assert capsys.readouterr().err.count("\n") == 1
