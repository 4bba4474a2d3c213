"""Issue 8's CLI fixes: the unknown-parameter hint names a command that works; a touchdown run
reports pp_reduction_pct null with the reason; `maglev analyze` says what it is doing on
stderr and prints pole tables as readable rows in text mode (JSON unchanged)."""

from __future__ import annotations

import json

from maglev_core import cli


def test_unknown_parameter_hint_is_a_working_command(capsys):
    assert cli.main(["simulate", "xu2017", "--set", "nosuch=1"]) == cli.EXIT_USAGE
    err = capsys.readouterr().err
    assert "(see: maglev params xu2017)" in err
    assert cli.main(["params", "xu2017"]) == 0
    assert cli.main(["simulate", "hu2009", "--set", "nosuch=1"]) == cli.EXIT_USAGE
    assert "(see: maglev params hu2009)" in capsys.readouterr().err


def test_touchdown_run_reports_no_reduction_and_why(capsys):
    assert cli.main(["simulate", "xu2017", "--set", "kp=2", "--duration", "0.3", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["touchdown"] and rep["stable"] is False
    assert rep["metrics"]["pp_reduction_pct"] is None
    assert "touched down" in rep["metrics"]["pp_reduction_note"]
    assert rep["verdict"]["level"] == "unstable"


def test_analyze_progress_on_stderr_and_pole_tables(monkeypatch, capsys):
    from maglev_core import analysis
    from maglev_core.analysis import common

    def fake(system, values, plots_dir=None):
        common.progress("stage one")
        return {"poles": {"pid": {"sampled": [{"s_real": -67.9, "f_hz": 0.0}, {"s_real": -90.6, "f_hz": 38.0}]}}}

    monkeypatch.setattr(analysis, "analyze", fake)
    assert cli.main(["analyze", "xu2017"]) == 0
    out = capsys.readouterr()
    assert "maglev analyze:" in out.err and "stage one" in out.err and "done in" in out.err
    lines = out.out.splitlines()
    assert any(line.split() == ["s_real", "f_hz"] for line in lines)
    assert any(line.split() == ["-90.6", "38"] for line in lines)
    assert "{'s_real'" not in out.out
    assert cli.main(["analyze", "xu2017", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["poles"]["pid"]["sampled"][1] == {"s_real": -90.6, "f_hz": 38.0}
