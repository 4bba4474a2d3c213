"""Hostile command lines, round two (issue 20, cases 8-11 on the CLI side): one memory ceiling
for every command that runs simulations (per worker and in total) and sane ``--workers``;
no traceback for a negative seed, a damaged ``--resume`` folder, a read-only ``--plots``
folder, a 5000-character ``base`` or an unwritable stdout; ``base`` only a shipped preset or
a file beside the preset; one number parser for every option, a BOM accepted, and a length
limit on every message."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from mounts import tmpfs

from maglev_core import budget, cli
from maglev_core.messages import MAX_MESSAGE_CHARS, one_line
from maglev_core.sweep import backends, engine

ROOT = Path(__file__).resolve().parents[1]
CEILING_S = 300.0
PREFIX = "maglev: error: "


def refused(capsys, *args) -> str:
    """main() in this process: exit 2 and exactly one line on stderr (returned)."""
    assert cli.main([str(a) for a in args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(PREFIX), err
    return err[0]


def run(*args, **kw):
    """The CLI in a child process; ``kw``: its stdout / stderr / preexec_fn."""
    return subprocess.run([sys.executable, "-m", "maglev_core", *map(str, args)], text=True,
                          timeout=CEILING_S, env={**os.environ, "PYTHONPATH": str(ROOT)}, **kw)


@pytest.fixture()
def nothing_runs(monkeypatch):
    """A refused command never starts a simulation, a warm-up or a worker pool."""
    from maglev_core.bearing import scenario as bearing_scenario
    from maglev_core.table import scenario as table_scenario

    def fail(*a, **k):
        raise AssertionError("work started before the check")

    for target in (bearing_scenario, table_scenario):
        monkeypatch.setattr(target, "run_scenario", fail)
    monkeypatch.setattr(engine, "warm_up", fail)
    monkeypatch.setattr(backends.LocalBackend, "prepare", fail)


@pytest.fixture()
def two_cores(monkeypatch):
    monkeypatch.setattr(backends, "usable_cores", lambda: 2)


# ------------------------------------------------------------ 8: one memory ceiling, sane --workers
@pytest.mark.parametrize("command", [
    ["simulate", "xu2017", "--duration", "2"],
    ["sweep", "xu2017", "--grid", "kg=500", "--duration", "2"],
    ["montecarlo", "hu2009", "--vary", "payload_kg=uniform:0:2", "--runs", "2", "--duration", "2"],
])
def test_the_memory_ceiling_covers_every_simulating_command(capsys, tmp_path, monkeypatch, nothing_runs, command):
    monkeypatch.setenv("MAGLEV_MAX_MEMORY_GB", "0.255")
    out = [] if command[0] == "simulate" else ["--out", tmp_path / "never"]
    line = refused(capsys, *command, *out)
    assert "of memory" in line and "ceiling 0.255 GB" in line
    assert not (tmp_path / "never").exists()


def test_a_sweep_point_too_large_for_one_worker_is_refused(capsys, tmp_path, nothing_runs):
    line = refused(capsys, "sweep", "xu2017", "--grid", "kg=400:500:2", "--set", "sample_rate_hz=50000",
                   "--duration", "600", "--out", tmp_path / "never")
    assert "per worker" in line and "6.85 GB" in line
    # a grid over the sample rate: its largest point counts
    line = refused(capsys, "sweep", "xu2017", "--grid", "sample_rate_hz=10000,50000", "--duration", "600",
                   "--out", tmp_path / "never")
    assert "6.85 GB" in line


def one_worker_ceiling() -> tuple[float, float, str]:
    """(a point's bytes, each worker's bytes, a --max-memory that fits the parent and exactly one
    worker) for a 0.2 s xu2017 point (~1 MB). A worker's own memory depends on whether workers
    are forked now (a pytest process with threads left by other modules spawns them)."""
    from maglev_core.presets import load_preset
    from maglev_core.systems import get_system

    point = budget.traces_bytes(get_system("bearing"), load_preset("xu2017").values, 0.2)
    assert 0.5e6 < point < 2e6
    worker = budget.FORKED_WORKER_BYTES if backends.forks() else budget.BASE_BYTES
    ceiling = (budget.study_bytes(point, 1, worker) + 0.5 * (worker + point)) / 1e9
    return point, worker, repr(ceiling)


def test_the_total_of_the_workers_is_refused_with_the_count_that_fits(capsys, tmp_path, nothing_runs, two_cores):
    point, worker, ceiling = one_worker_ceiling()
    line = refused(capsys, "sweep", "xu2017", "--grid", "kg=400:500:2", "--duration", "0.2", "--workers", "2",
                   "--max-memory", ceiling, "--out", tmp_path / "never")
    assert f"2 workers and the parent process need about {budget.gb(budget.study_bytes(point, 2, worker))}" in line
    assert "--workers 1 or fewer" in line
    line = refused(capsys, "analyze", "xu2017", "--map", "kg=0:1500:3,krc=0:2:3", "--max-memory", "0.26")
    assert "in total" in line


def test_the_default_worker_count_shrinks_to_the_ceiling(capsys, tmp_path, two_cores):
    _, _, ceiling = one_worker_ceiling()
    out = tmp_path / "s"
    assert cli.main(["sweep", "xu2017", "--grid", "kg=400:500:2", "--duration", "0.2", "--max-memory", ceiling,
                     "--metric", "stable", "--out", str(out)]) == 0
    assert "on 1 local worker process" in capsys.readouterr().out


@pytest.mark.parametrize("flag", ["-1", "0", "-0.5"])
def test_a_non_positive_ceiling_is_refused(capsys, tmp_path, nothing_runs, flag):
    assert "--max-memory must be a positive" in refused(capsys, "simulate", "xu2017", "--max-memory", flag)
    assert "--max-memory must be a positive" in refused(capsys, "sweep", "xu2017", "--grid", "kg=400:500:2",
                                                        "--max-memory", flag, "--out", tmp_path / "never")


def test_workers_are_bounded_by_the_cores_and_the_points(capsys, tmp_path, nothing_runs, two_cores):
    line = refused(capsys, "sweep", "xu2017", "--grid", "kg=400:500:2", "--workers", "40", "--out", tmp_path / "n")
    assert "--workers 40 is more than 4" in line and "2 cores" in line
    assert backends.local_workers(4, 2) == 2          # never more processes than points
    assert backends.local_workers(None, 1) == 1 and backends.local_workers(None, 100) == 2


def test_workers_never_outnumber_the_points(capsys, tmp_path, two_cores):
    assert cli.main(["sweep", "xu2017", "--grid", "kg=400:500:2", "--duration", "0.05", "--workers", "4",
                     "--metric", "stable", "--out", str(tmp_path / "s")]) == 0
    assert "on 2 local worker processes" in capsys.readouterr().out


# ------------------------------------------------------------------------- 9: no tracebacks
def test_a_negative_seed_is_one_line(capsys, tmp_path, nothing_runs):
    line = refused(capsys, "montecarlo", "hu2009", "--vary", "payload_kg=uniform:0:2", "--seed", "-1",
                   "--out", tmp_path / "never")
    assert "--seed" in line and "≥ 0" in line


@pytest.fixture(scope="module")
def finished_sweep(tmp_path_factory):
    """A finished 3-point sweep (its folder is copied and damaged by the tests below)."""
    out = tmp_path_factory.mktemp("sweep") / "s"
    assert cli.main(["sweep", "xu2017", "--grid", "kg=400:600:3", "--duration", "0.05", "--workers", "1",
                     "--metric", "stable", "--out", str(out)]) == 0
    return out


SWEEP_ARGS = ["sweep", "xu2017", "--grid", "kg=400:600:3", "--duration", "0.05", "--workers", "1",
              "--metric", "stable", "--resume", "--out"]


@pytest.mark.parametrize("garbage", [b"\x00\xff\xfe\x80binary\n", b"42\n", b'{"i":"abc"}\n', b'{"i": 1}\n',
                                     b'{"i": -3, "r": {}}\n', b"[1, 2]\n", b'{"i": true, "r": {}}\n'])
def test_resume_skips_journal_lines_that_are_not_points(capsys, tmp_path, finished_sweep, garbage):
    out = tmp_path / "s"
    shutil.copytree(finished_sweep, out)
    journal = out / "points.jsonl"
    lines = journal.read_bytes().splitlines(keepends=True)
    journal.write_bytes(lines[0] + garbage)          # point 0 kept; points 1, 2 run again
    assert cli.main([*SWEEP_ARGS, str(out)]) == 0
    captured = capsys.readouterr()
    assert "Traceback" not in captured.err and "not finished points" in captured.err
    assert (out / "points.csv").read_text() == (finished_sweep / "points.csv").read_text()
    assert json.loads((out / "summary.json").read_text())["complete"] is True


@pytest.mark.parametrize("damage, message", [
    (lambda out: (out / "spec.json").write_bytes(b'{"kind": "sweep", "base'), "not JSON"),
    (lambda out: (out / "spec.json").write_bytes(b"\xff\xfe\x00\x01"), "not JSON"),
    (lambda out: (out / "spec.json").write_text("[1, 2, 3]"), "not a study's spec"),
    (lambda out: ((out / "spec.json").unlink(), (out / "spec.json").mkdir()), "not a regular file"),
    (lambda out: ((out / "points.jsonl").unlink(), (out / "points.jsonl").mkdir()), "a folder"),
    (lambda out: ((out / "points.jsonl").unlink(), os.mkfifo(out / "points.jsonl")), "FIFO"),
])
def test_a_damaged_resume_folder_is_one_line(capsys, tmp_path, finished_sweep, nothing_runs, damage, message):
    out = tmp_path / "s"
    shutil.copytree(finished_sweep, out)
    damage(out)
    assert message in refused(capsys, *SWEEP_ARGS, out)


@pytest.fixture()
def read_only_dir(tmp_path):
    """A folder no file can be created in: a read-only tmpfs as root (root ignores modes), else mode 0o500."""
    ro = tmp_path / "ro"
    ro.mkdir()
    if os.geteuid() == 0:
        with tmpfs(ro, "ro,size=64k"):
            yield ro
    else:
        ro.chmod(0o500)
        try:
            yield ro
        finally:
            ro.chmod(0o700)


def test_plots_to_a_read_only_folder_is_refused_before_the_work(capsys, read_only_dir, nothing_runs, monkeypatch):
    from maglev_core.analysis.bearing import report

    monkeypatch.setattr(report, "report", lambda *a, **k: pytest.fail("analysed before --plots was checked"))
    for args in (["analyze", "xu2017", "--map", "kg=0:1500:5,krc=0:2:5"], ["analyze", "xu2017"]):
        for plots in (read_only_dir, read_only_dir / "new" / "deeper"):
            line = refused(capsys, *args, "--plots", plots)
            assert "--plots" in line and "None" not in line, line
            assert "Read-only file system" in line or "Permission denied" in line, line


def test_a_5000_character_base_is_one_line(capsys, tmp_path):
    f = tmp_path / "long.toml"
    f.write_text(f'base = "{"a" * 5000}"\n')
    for args in (["simulate", f], ["dashboard", "--port", "0", "--preset", f]):
        line = refused(capsys, *args)
        assert "base must name a shipped preset" in line and len(line) < 300


def test_stdout_to_a_full_device_is_one_line():
    """/dev/full only ever as the child's stdout (opened for writing, nothing else)."""
    with open("/dev/full", "w") as full:
        proc = run("params", "xu2017", stdout=full, stderr=subprocess.PIPE)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert proc.stderr.strip().splitlines() == [f"{PREFIX}cannot write to standard output: No space left on device"]


def test_a_closed_stdout_is_one_line():
    proc = run("params", "xu2017", stderr=subprocess.PIPE, preexec_fn=lambda: os.close(1))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert proc.stderr.strip().splitlines() == [f"{PREFIX}standard output is closed (redirect it to a file or /dev/null)"]


# -------------------------------------------------- 10: base only a shipped name or a file beside
def test_base_paths_are_refused_by_their_form_alone(capsys, tmp_path):
    (tmp_path / "elsewhere").mkdir()
    (tmp_path / "elsewhere" / "real.toml").write_text('base = "xu2017"\n')
    home = tmp_path / "home"
    home.mkdir()
    lines = {}
    for base in ("../elsewhere/real", "../elsewhere/missing", str(tmp_path / "elsewhere" / "real.toml"),
                 "/nonexistent/x.toml", "sub/x", ".hidden", "a\\b"):
        f = home / "p.toml"
        f.write_text(f"base = {json.dumps(base)}\n")
        lines[base] = refused(capsys, "simulate", f).rpartition(", got ")[0]
    assert len(set(lines.values())) == 1, lines     # existing or not: the same words
    assert "base must name a shipped preset or a .toml file in the same folder" in lines["sub/x"]


def test_an_uploaded_setup_cannot_probe_the_servers_files(tmp_path):
    """The dashboard's upload goes through the same rule: a file that exists on the server and
    one that does not give the same words, and no key of the file is listed."""
    pytest.importorskip("viser")
    from app.setup_panel import parse_upload
    from maglev_core.presets import PresetError

    secret = tmp_path / "secret.toml"
    secret.write_text('token = "x"\nother = 1\n')
    words = set()
    for base in (str(secret), str(tmp_path / "missing.toml"), f"../../../../..{secret}", "../../etc/none"):
        with pytest.raises(PresetError) as info:
            parse_upload("setup.toml", f"base = {json.dumps(base)}\n".encode())
        msg = str(info.value)
        assert "token" not in msg and "other" not in msg
        words.add(msg.rpartition(", got ")[0])
    assert len(words) == 1, words


def test_a_users_preset_named_like_a_shipped_one_starts_from_the_shipped_one(tmp_path):
    from maglev_core.presets import load_preset

    (tmp_path / "xu2017.toml").write_text('base = "xu2017"\n[params]\nkp = 1.25\n')
    (tmp_path / "mine.toml").write_text('base = "xu2017"\n[params]\nki = 3.5\n')
    shipped = load_preset("xu2017").values
    own = load_preset(tmp_path / "xu2017.toml").values
    assert own == {**shipped, "kp": 1.25}
    mine = load_preset(str(tmp_path / "mine.toml")).values   # its neighbour first, then the shipped one
    assert mine == {**shipped, "kp": 1.25, "ki": 3.5}


def test_a_real_loop_beside_the_preset_is_still_found(capsys, tmp_path):
    (tmp_path / "a.toml").write_text('base = "b"\n')
    (tmp_path / "b.toml").write_text('base = "a"\n')
    assert "base chain loops (a -> b -> a)" in refused(capsys, "simulate", tmp_path / "a.toml")


# --------------------------------------------- 11: one number parser, a BOM, a length limit
@pytest.mark.parametrize("args", [
    ["sweep", "xu2017", "--grid", "kg=1_500:1400:3"],
    ["sweep", "xu2017", "--grid", "kg=400:500:٣"],
    ["sweep", "xu2017", "--grid", "kg=٤٠٠:500:3"],
    ["sweep", "xu2017", "--grid", "kg=400:500:3", "--duration", "1_0"],
    ["sweep", "xu2017", "--grid", "kg=400:500:3", "--duration", "٣"],
    ["sweep", "xu2017", "--grid", "kg=400:500:3", "--workers", "２"],
    ["sweep", "xu2017", "--grid", "kg=400:500:3", "--workers", "1_0"],
    ["montecarlo", "xu2017", "--vary", "kg=uniform:1_00:200"],
    ["montecarlo", "xu2017", "--vary", "kg=uniform:100:200", "--runs", "١٠"],
    ["montecarlo", "xu2017", "--vary", "kg=uniform:100:200", "--seed", "1_0"],
    ["analyze", "xu2017", "--map", "kg=0:1_500:3,krc=0:2:3"],
    ["analyze", "xu2017", "--map", "kg=0:1500:3,krc=0:2:3", "--workers", "٢"],
    ["dashboard", "--port", "8_080"],
])
def test_every_numeric_option_uses_the_one_parser(capsys, tmp_path, nothing_runs, args):
    out = ["--out", tmp_path / "never"] if args[0] in ("sweep", "montecarlo") else []
    line = refused(capsys, *args, *out)
    assert "expected a" in line and ("number like" in line), line
    assert not (tmp_path / "never").exists()


def test_a_bom_at_the_start_of_a_preset_is_accepted(tmp_path):
    from maglev_core.presets import load_preset

    text = 'base = "xu2017"\n[params]\nkp = 1.25\n'
    (tmp_path / "plain.toml").write_text(text, encoding="utf-8")
    (tmp_path / "bom.toml").write_bytes(b"\xef\xbb\xbf" + text.encode())
    assert load_preset(tmp_path / "bom.toml").values == load_preset(tmp_path / "plain.toml").values


def test_messages_have_a_length_limit(capsys, tmp_path):
    line = refused(capsys, "simulate", "xu2017", "--set", "x" * 5000 + "=1")
    assert len(line) <= len(PREFIX) + MAX_MESSAGE_CHARS and line.endswith("…")
    assert one_line("a\nb\x1bc") == "a b\\x1bc"
