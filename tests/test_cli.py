"""The maglev command line: outputs, and one-line errors with exit code 2 for bad input."""

import csv
import json
import subprocess
import sys

import pytest

from maglev_core.cli import main


def run_cli(*args):
    proc = subprocess.run([sys.executable, "-m", "maglev_core", *args], capture_output=True, text=True, timeout=300)
    return proc.returncode, proc.stdout, proc.stderr


def test_presets_lists_with_descriptions(capsys):
    assert main(["presets"]) == 0
    out = capsys.readouterr().out
    assert "xu2017" in out and "[bearing]" in out


def test_params_lists_every_parameter_with_units(capsys):
    from maglev_core.bearing import SPACE

    assert main(["params", "xu2017"]) == 0
    out = capsys.readouterr().out
    for p in SPACE:
        assert p.name in out


def test_simulate_json_has_the_documented_keys(capsys):
    assert main(["simulate", "xu2017", "--json", "--duration", "0.2", "--set", "speed_hz=150"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["preset"] == "xu2017" and isinstance(r["stable"], bool) and isinstance(r["touchdown"], bool)
    for block in ("before", "after"):
        assert set(r["metrics"][block]) >= {"dc_current_A", "pp_current_A", "rms_current_A",
                                            "supply_current_A", "power_W", "offset_um"}
    assert "settling_time_s" in r["metrics"]


def test_simulate_accepts_the_documented_set_names(capsys):
    names = ["speed_hz=180", "kp=0.45", "ki=9", "kd=0.0006", "kg=400", "krc=0.5", "unbalance_um=3",
             "mass_kg=16", "sample_rate_hz=10000", "enable_at_s=0.05"]
    assert main(["simulate", "xu2017", "--json", "--duration", "0.15", *sum([["--set", n] for n in names], [])]) == 0
    assert json.loads(capsys.readouterr().out)["stable"] in (True, False)


def test_simulate_writes_csv(tmp_path, capsys):
    path = tmp_path / "run.csv"
    assert main(["simulate", "xu2017", "--duration", "0.01", "--csv", str(path)]) == 0
    rows = list(csv.reader(line for line in path.open() if not line.startswith("#")))   # setup header
    assert rows[0][:5] == ["t_s", "x_um", "y_um", "ix_A", "iy_A"]
    assert len(rows) == 1 + 200


@pytest.mark.parametrize("args, needle", [
    (["simulate", "nosuch"], "unknown preset"),
    (["simulate", "xu2017", "--set", "warp=1"], "unknown parameter 'warp'"),
    (["simulate", "xu2017", "--set", "kp=abc"], "expected a number"),
    (["simulate", "xu2017", "--set", "kp=nan"], "finite"),
    (["simulate", "xu2017", "--set", "speed_hz=5000"], "outside the allowed range"),
    (["simulate", "xu2017", "--set", "kp"], "NAME=VALUE"),
    (["simulate", "xu2017", "--set", "enable_rc=maybe"], "true or false"),
    (["simulate", "xu2017", "--duration", "-1"], "--duration"),
    (["simulate", "xu2017", "--duration", "x"], "expected a number"),
    (["simulate", "xu2017", "--csv", "/nonexistent/dir/out.csv"], "cannot write"),
    (["frobnicate"], "invalid choice"),
    (["dashboard", "--port", "99999"], "--port must be"),
    (["dashboard", "--port", "x"], "expected a number"),
    (["dashboard", "--preset", "nosuch"], "unknown preset"),
])
def test_bad_input_is_one_line_exit_2(args, needle):
    code, out, err = run_cli(*args)
    assert code == 2
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], err


@pytest.mark.parametrize("content, needle", [
    ("system = \"bearing\"\n[params]\nkp = 0.4\n", "no value for"),
    ("system = \"bearing\"\n[params\n", "not valid TOML"),
    ("base = \"xu2017\"\n[params]\nkp = \"fast\"\n", "expected a number"),
    ("base = \"xu2017\"\n[params]\nturbo = 1\n", "unknown parameter"),
    ("system = \"spaceship\"\n", "unknown system"),
    ("base = \"xu2017\"\ncolour = \"red\"\n", "unknown top-level key"),
])
def test_broken_preset_file_is_one_line_exit_2(tmp_path, content, needle):
    path = tmp_path / "broken.toml"
    path.write_text(content)
    code, out, err = run_cli("simulate", str(path))
    assert code == 2 and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1 and needle in err, err


def test_derived_preset_file_runs(tmp_path, capsys):
    path = tmp_path / "mine.toml"
    path.write_text('base = "xu2017"\ndescription = "slower"\n[params]\nspeed_hz = 120.0\n')
    assert main(["simulate", str(path), "--json", "--duration", "0.15"]) == 0
    assert json.loads(capsys.readouterr().out)["preset"] == "mine"


def test_parameter_docs_are_generated_from_the_declarations():
    from pathlib import Path

    from maglev_core.cli import parameters_doc

    committed = (Path(__file__).resolve().parent.parent / "docs" / "parameters.md").read_text(encoding="utf-8")
    assert committed == parameters_doc(), "docs/parameters.md is stale: run `maglev params --doc > docs/parameters.md`"
