"""maglev sweep / montecarlo / analyze --map: a sweep point is exactly `maglev simulate`, results
do not depend on the backend, the paired interval is what a hand computation gives, bad input
is one line with exit 2 and nothing written, and Ctrl-C keeps the finished points."""

import csv
import json
import math
import signal
import subprocess
import sys

import numpy as np
import polling
import pytest

from interruptible import sigint_default
from maglev_core.cli import main
from maglev_core.sweep import engine, stats


#: ceiling of one CLI run in a subprocess (a loaded machine: imports alone take tens of seconds)
CLI_CEILING_S = 300


def run_cli(*args, timeout=CLI_CEILING_S):
    proc = subprocess.run([sys.executable, "-m", "maglev_core", *args], capture_output=True, text=True,
                          timeout=timeout)
    return proc.returncode, proc.stdout, proc.stderr


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def cell_equals(cell: str, value) -> bool:
    if value is None:
        return cell == ""
    if isinstance(value, bool):
        return cell == ("true" if value else "false")
    if isinstance(value, (int, float)):
        return cell != "" and float(cell) == float(value)
    return cell == str(value)


@pytest.mark.parametrize("preset, grid, point, duration", [
    ("xu2017", ["kg=300:900:2", "krc=0.2,0.8"], {"kg": "900.0", "krc": "0.2"}, "0.15"),
    ("hu2009", ["controller=pid,fuzzy-pid"], {"controller": "pid"}, "1.1"),
])
def test_a_sweep_point_is_the_single_simulate_run_exactly(tmp_path, preset, grid, point, duration):
    out = tmp_path / "s"
    args = ["sweep", preset, "--duration", duration, "--workers", "1", "--out", str(out)]
    for g in grid:
        args += ["--grid", g]
    assert main(args) == 0
    rows = read_csv(out / "points.csv")
    row = next(r for r in rows if all(r[k] == v for k, v in point.items()))
    sets = [f"--set={k}={v}" for k, v in point.items()]
    code, stdout, stderr = run_cli("simulate", preset, "--duration", duration, "--json", *sets)
    assert code == 0, stderr
    single = engine.flatten(json.loads(stdout))
    single.pop("preset"), single.pop("system")
    assert len(single) > 5
    for path, value in single.items():
        assert path in row, path
        assert cell_equals(row[path], value), (path, row[path], value)
    # the netCDF holds the same numbers
    import xarray as xr

    with xr.open_dataset(out / "result.nc", engine="scipy") as ds:
        assert int(ds["done"].sum()) == len(rows)
        if preset == "xu2017":
            v = float(ds["metrics.after.pp_current_A"].sel(kg=900.0, krc=0.2))
            assert v == single["metrics.after.pp_current_A"]


MC = ["montecarlo", "xu2017", "--vary", "kg=uniform:200:900", "--vary", "unbalance_um=normal:1.0:0.3",
      "--runs", "5", "--seed", "11", "--compare", "krc=0.4,0.8", "--duration", "0.12", "--set", "warmup_s=0.1",
      "--metric", "metrics.after.power_W", "--metric", "metrics.after.pp_current_A"]


def test_same_seed_same_table_on_one_two_workers_and_a_dask_cluster(tmp_path, capsys):
    from maglev_core.sweep.backends import start_local_cluster

    outs = {}
    for label, extra in (("w1", ["--workers", "1"]), ("w2", ["--workers", "2"])):
        assert main([*MC, *extra, "--out", str(tmp_path / label)]) == 0
        outs[label] = capsys.readouterr().out
    cluster = start_local_cluster(2)
    try:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        assert main([*MC, "--scheduler", cluster.scheduler_address, "--out", str(tmp_path / "dask")]) == 0
        outs["dask"] = capsys.readouterr().out
    finally:
        cluster.close()
    summaries = {k: json.loads((tmp_path / k / "summary.json").read_text()) for k in outs}
    journals = {k: sorted((tmp_path / k / "points.jsonl").read_text().splitlines()) for k in outs}
    assert summaries["w1"]["stats"] == summaries["w2"]["stats"] == summaries["dask"]["stats"]
    assert journals["w1"] == journals["w2"] == journals["dask"]
    assert (tmp_path / "w1" / "points.csv").read_text() == (tmp_path / "dask" / "points.csv").read_text()
    assert "Dask cluster" in summaries["dask"]["backend"]
    # the draws are the seed's: the same seed draws the same, another seed differently
    from maglev_core.sweep import spec
    from maglev_core.bearing.params import SPACE

    dists = [spec.parse_distribution(SPACE, "kg=uniform:200:900"),
             spec.parse_distribution(SPACE, "unbalance_um=normal:1.0:0.3")]
    kg_csv = [float(r["kg"]) for r in read_csv(tmp_path / "w1" / "points.csv") if r["variant"] == "krc=0.4"]
    assert [d["kg"] for d in spec.draw_values(dists, 5, 11)[0]] == kg_csv
    assert [d["kg"] for d in spec.draw_values(dists, 5, 12)[0]] != kg_csv


def test_paired_interval_matches_a_hand_computation():
    base = np.array([1.0, 2.0, 3.0, 4.0, 5.0, np.nan])
    other = np.array([1.5, 2.1, 3.9, 4.2, 5.8, 7.0])
    d = np.array([0.5, 0.1, 0.9, 0.2, 0.8])          # the run with a NaN is not a pair
    mean = d.sum() / 5
    s = math.sqrt(((d - mean) ** 2).sum() / 4)
    t_975_4 = 2.7764451051977987                       # Student t, 97.5 %, 4 degrees of freedom
    p = stats.paired(base, other)
    assert p["n"] == 5
    assert p["mean_diff"] == pytest.approx(mean, rel=1e-12)
    assert p["ci95"] == pytest.approx([mean - t_975_4 * s / math.sqrt(5), mean + t_975_4 * s / math.sqrt(5)],
                                      rel=1e-9)
    assert p["verdict"].startswith("higher by 0.5")
    assert stats.paired(base, base)["verdict"].startswith("too few") is False
    assert "no difference" in stats.paired(base[:5], base[:5] + np.array([0.1, -0.1, 0.2, -0.2, 0.0]))["verdict"]
    r = stats.rate(np.array([1.0, 0.0, 0.0, 1.0, np.nan]))
    assert (r["n"], r["count"], r["rate"]) == (4, 2, 0.5)


def test_montecarlo_paired_interval_from_its_own_csv(tmp_path, capsys):
    out = tmp_path / "mc"
    assert main([*MC, "--workers", "1", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "paired krc=0.8 − krc=0.4" in text
    rows = read_csv(out / "points.csv")
    path = "metrics.after.power_W"
    a = np.array([float(r[path]) for r in rows if r["variant"] == "krc=0.4"])
    b = np.array([float(r[path]) for r in rows if r["variant"] == "krc=0.8"])
    # same draws for both variants (paired)
    assert [r["kg"] for r in rows if r["variant"] == "krc=0.4"] == [r["kg"] for r in rows if r["variant"] == "krc=0.8"]
    d = b - a
    half = 2.7764451051977987 * d.std(ddof=1) / math.sqrt(d.size)
    got = json.loads((out / "summary.json").read_text())["stats"][path]["paired"]["krc=0.8 − krc=0.4"]
    assert got["ci95"] == pytest.approx([d.mean() - half, d.mean() + half], rel=1e-9)
    s = json.loads((out / "summary.json").read_text())["stats"][path]["variants"]["krc=0.4"]
    assert s["mean"] == pytest.approx(a.mean(), rel=1e-12) and s["q50"] == pytest.approx(np.median(a), rel=1e-12)


BAD = [
    (["sweep", "xu2017", "--grid", "nonsense=0:1:3"], "unknown parameter"),
    (["sweep", "xu2017", "--grid", "kg=0:99999:3"], "outside the allowed range"),
    (["sweep", "xu2017", "--grid", "kg=0:100:0"], "N must be"),
    (["sweep", "xu2017", "--grid", "kg=0:100:2.5"], "N must be"),
    (["sweep", "xu2017", "--grid", "kg=0:100"], "START:STOP:N"),
    (["sweep", "xu2017"], "--grid"),
    (["sweep", "xu2017", "--grid", "kg=0:100:2", "--set", "kg=3"], "both"),
    (["sweep", "xu2017", "--grid", "kg=0:100:2", "--workers", "0"], "--workers"),
    (["sweep", "xu2017", "--grid", "kg=0:100:2", "--duration", "0.05", "--metric", "metrics.after.pp_curent_A"],
     "did you mean metrics.after.pp_current_A"),
    (["montecarlo", "xu2017", "--vary", "kg=uniform:1"], "uniform:A:B"),
    (["montecarlo", "xu2017", "--vary", "kg=gauss:1:2"], "uniform:A:B"),
    (["montecarlo", "xu2017", "--vary", "kg=normal:100:-1"], "SIGMA"),
    (["montecarlo", "xu2017", "--vary", "kg=uniform:9:x"], "expected a number"),
    (["montecarlo", "xu2017", "--vary", "kg=uniform:900:100"], "A ≤ B"),
    (["montecarlo", "xu2017", "--vary", "enable_rc=uniform:0:1"], "only numeric"),
    (["montecarlo", "xu2017", "--vary", "kg=uniform:0:100", "--runs", "0"], "--runs"),
    (["montecarlo", "xu2017", "--vary", "kg=uniform:0:100", "--compare", "krc=0.5"], "at least two"),
    (["analyze", "xu2017", "--map", "kg=0:900:3,bogus=0:1:3"], "unknown parameter"),
]


@pytest.mark.parametrize("args, message", BAD)
def test_bad_input_is_one_line_exit_2_and_nothing_written(tmp_path, capsys, args, message):
    out = tmp_path / "never"
    extra = [] if args[0] == "analyze" else ["--out", str(out)]
    assert main([*args, *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("maglev: error:") and "\n" not in err and message in err, err
    assert not out.exists()


def test_unreachable_scheduler_is_reported_not_waited_for(tmp_path):
    import socket

    with socket.socket() as s:  # a loopback port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    out = tmp_path / "never"
    # the ceiling (run_cli raises if the CLI is still waiting) is what fails a hang; the client's
    # own give-up time (8 s) is a figure, not something a loaded machine can assert
    code, _, err = run_cli("sweep", "xu2017", "--grid", "kg=0:100:2", "--scheduler", f"tcp://127.0.0.1:{port}",
                           "--out", str(out))
    assert code == 2 and "cannot reach the Dask scheduler" in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_a_full_folder_is_not_overwritten(tmp_path, capsys):
    out = tmp_path / "s"
    out.mkdir()
    (out / "keep.txt").write_text("x")
    assert main(["sweep", "xu2017", "--grid", "kg=0:100:2", "--out", str(out)]) == 2
    assert "not empty" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["keep.txt"]


def test_ctrl_c_keeps_finished_points_and_resume_completes(tmp_path):
    out = tmp_path / "s"
    # 1000 cheap points (a 0.02 s warm-up, 0.15 s runs): enough that the sweep is still
    # running when the first batch is in the journal, little to run again on --resume
    args = [sys.executable, "-m", "maglev_core", "sweep", "xu2017", "--grid", "kg=0:900:40",
            "--grid", "krc=0:0.8:25", "--duration", "0.15", "--set", "warmup_s=0.02", "--workers", "1",
            "--out", str(out), "--metric", "metrics.after.power_W"]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=sigint_default)
    journal = out / "points.jsonl"
    try:
        assert polling.wait_until(lambda: proc.poll() is not None
                                  or (journal.is_file() and journal.read_text().count("\n") >= 1),
                                  2 * polling.CEILING_S, 0.02), "no point in the journal"
        assert proc.poll() is None, "the sweep ended before it could be interrupted"
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=CLI_CEILING_S)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "interrupted" in err and "--resume" in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is False and 0 < summary["n_done"] < 1000
    rows = read_csv(out / "points.csv")
    assert len(rows) == 1000
    done = [r for r in rows if r["done"] == "true"]
    assert len(done) == summary["n_done"]
    assert all(r["metrics.after.power_W"] == "" for r in rows if r["done"] == "false")
    kept = {r["index"]: r["metrics.after.power_W"] for r in done}

    code, stdout, err = run_cli(*args[3:], "--resume", timeout=600)
    assert code == 0, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] is True and summary["n_done"] == 1000
    rows = read_csv(out / "points.csv")
    assert all(r["done"] == "true" for r in rows)
    assert all(rows[int(i)]["metrics.after.power_W"] == v for i, v in kept.items())
    # a resumed point is still exactly the single run
    from maglev_core.presets import load_preset

    v = dict(load_preset("xu2017").values, warmup_s=0.02)
    last = rows[-1]
    single = engine.run_point("bearing", {**v, "kg": float(last["kg"]), "krc": float(last["krc"])}, 0.15)
    assert float(last["metrics.after.power_W"]) == single["metrics.after.power_W"]
    assert (out / "map.png").is_file()


def test_analyze_map_matches_the_eigenvalues(capsys):
    """The map's stable cells against an independent oracle: the eigenvalues of python-control's
    full sampled loop at each point (the RC delay line as states)."""
    assert main(["analyze", "xu2017", "--map", "kg=0:1500:4,krc=0.4:0.8:2", "--json", "--workers", "1"]) == 0
    m = json.loads(capsys.readouterr().out)["map"]
    from maglev_core.analysis.bearing.verdict import full_eigenvalue_count
    from maglev_core.presets import load_preset

    v = dict(load_preset("xu2017").values)
    for i, kg in enumerate(m["axes"][0][1]):
        for j, krc in enumerate(m["axes"][1][1]):
            unstable = full_eigenvalue_count({**v, "kg": kg, "krc": krc})
            assert m["stable"][i][j] == (unstable == 0), (kg, krc, unstable)
    assert any(any(r) for r in m["stable"]) and not all(all(r) for r in m["stable"])
