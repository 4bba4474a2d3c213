"""Save and load a setup: preset TOML with only the changed values, CSV header with every value,
both readable by `maglev simulate`."""

from __future__ import annotations

import json

import numpy as np
import pytest

from maglev_core.cli import main
from maglev_core.presets import PresetError, load_preset
from maglev_core.setup_file import SetupError, changed_values, csv_header, preset_toml, setup_from_csv


def test_preset_toml_has_base_and_only_changed_values(tmp_path):
    base = load_preset("xu2017").values
    values = {**base, "kp": 0.55, "enable_rc": not base["enable_rc"], "speed_hz": 150.0}
    text = preset_toml("xu2017", values, base)
    assert 'base = "xu2017"' in text
    assert text.count(" = ") == 2 + 3          # base, description + three changed values
    path = tmp_path / "mine.toml"
    path.write_text(text)
    assert load_preset(path).values == values


def test_changed_values_is_empty_for_the_preset_itself():
    v = load_preset("hu2009").values
    assert changed_values(v, v) == {}


def test_simulate_reruns_a_saved_setup(tmp_path, capsys):
    base = load_preset("xu2017").values
    path = tmp_path / "setup.toml"
    path.write_text(preset_toml("xu2017", {**base, "unbalance_um": 7.0}, base))
    assert main(["simulate", str(path), "--duration", "0.01", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["preset"] == "setup"


def test_csv_header_round_trip_through_maglev_simulate(tmp_path, capsys):
    first = tmp_path / "run.csv"
    assert main(["simulate", "xu2017", "--duration", "0.01", "--set", "kp=0.45", "--csv", str(first)]) == 0
    text = first.read_text()
    assert text.startswith("# Maglev Lab ") and "preset xu2017" in text.splitlines()[0]
    header = [ln for ln in text.splitlines() if ln.startswith("#")]
    values = load_preset("xu2017").values
    assert all(any(ln.startswith(f"# {k} = ") for ln in header) for k in values)   # every value
    back = load_preset(first)
    assert back.values == {**values, "kp": 0.45}
    data = np.loadtxt(first, delimiter=",", skiprows=len(header) + 1)   # the data still parse
    assert data.shape[0] == 200
    capsys.readouterr()
    second = tmp_path / "again.csv"
    assert main(["simulate", str(first), "--duration", "0.01", "--csv", str(second)]) == 0
    assert np.allclose(np.loadtxt(first, delimiter=",", skiprows=len(header) + 1),
                       np.loadtxt(second, delimiter=",", skiprows=len(header) + 1))


def test_a_csv_without_header_is_a_one_line_error(tmp_path, capsys):
    path = tmp_path / "plain.csv"
    path.write_text("t_s,x_um\n0,1\n")
    with pytest.raises(PresetError, match="no setup header"):
        load_preset(path)
    assert main(["simulate", str(path)]) == 2
    assert "no setup header" in capsys.readouterr().err
    with pytest.raises(SetupError):
        setup_from_csv("# just a comment\n1,2\n")


def test_csv_header_lists_every_value():
    values = load_preset("hu2009").values
    h = csv_header("table", "hu2009", values)
    assert h.endswith("\n") and h.count("\n") == len(values) + 6
