"""Hu 2009 through the CLI: JSON keys, --set, and bad input (one line, exit 2, no traceback)."""

import json
import subprocess
import sys

import pytest

from maglev_core.cli import main


def test_simulate_json_has_the_keys(capsys):
    assert main(["simulate", "hu2009", "--json", "--set", "controller=pid", "--duration", "1.3"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["preset"] == "hu2009" and rep["system"] == "table" and rep["controller"] == "pid"
    for key in ("stable", "touchdown"):
        assert isinstance(rep[key], bool)
    step, push = rep["metrics"]["step"], rep["metrics"]["push"]
    assert set(step) >= {"overshoot_pct", "rise_time_s", "settling_time_s", "steady_state_error_pct", "roll", "pitch"}
    assert set(push) >= {"peak_mm", "recovery_time_s", "final_error_mm", "roll", "pitch"}


def test_payload_set_works(capsys):
    assert main(["simulate", "hu2009", "--json", "--set", "payload_kg=0.5", "--duration", "0.2"]) == 0
    assert json.loads(capsys.readouterr().out)["payload_kg"] == 0.5


@pytest.mark.parametrize("setting", ["controller=foo", "payload_kg=-1", "decoupling=maybe",
                                     "kp_z=abc", "no_such_param=1", "sample_rate_hz=nan"])
def test_bad_values_are_one_line_exit_2(capsys, setting):
    assert main(["simulate", "hu2009", "--set", setting]) == 2
    err = capsys.readouterr().err
    assert err.startswith("maglev: error:") and err.count("\n") == 1


def test_bad_value_in_a_real_process_has_no_traceback():
    proc = subprocess.run([sys.executable, "-m", "maglev_core", "simulate", "hu2009", "--set", "controller=foo"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and proc.stderr.count("\n") == 1
    assert "controller" in proc.stderr


def test_params_lists_every_table_parameter(capsys):
    from maglev_core.table import SPACE

    assert main(["params", "hu2009"]) == 0
    out = capsys.readouterr().out
    for name in SPACE.names:
        assert name in out
