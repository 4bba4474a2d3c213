"""Careless and hostile command lines (issue 10): one line on stderr, exit 2, never a traceback;
output files complete or absent (full disk, Ctrl-C); memory estimated before a run."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import polling
import pytest

from interruptible import sigint_default
from mounts import tmpfs
from maglev_core import cli
from maglev_core.numbers import NumberError, format_number, parse_number

ROOT = Path(__file__).resolve().parents[1]
CEILING_S = 300.0


def run(*args, env=None, cwd=None):
    return subprocess.run([sys.executable, "-m", "maglev_core", *args], capture_output=True, text=True,
                          timeout=CEILING_S, cwd=cwd, env={**os.environ, "PYTHONPATH": str(ROOT), **(env or {})})


def one_line_exit_2(proc) -> str:
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("maglev: error: "), proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr
    return lines[0]


def in_process(capsys, *args) -> str:
    """main() in this process (fast): the one line it prints, with exit code 2."""
    assert cli.main(list(args)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("maglev: error: "), err
    return err[0]


def test_numbers_are_ascii_decimal_only():
    assert parse_number("6.2e-4") == 0.00062 and parse_number(" -5 ") == -5.0 and parse_number(".5") == 0.5
    assert parse_number("1E3") == 1000.0 and parse_number("1e308") == 1e308
    for bad in ("٣", "１", "0x10", "1,5", "1_000", "inf", "nan", "1e309", "", "1.2.3", "e5", "--1", "1e"):
        with pytest.raises(NumberError):
            parse_number(bad)
    for v in (0.00062, 1e-05, 500.0, 0.1 + 0.2, 12345678901234.5):
        assert parse_number(format_number(v)) == v


@pytest.mark.parametrize("value", ["٣", "１", "0x10", "1,5", "nan", "inf", "1e309", "1_0"])
def test_set_refuses_non_ascii_or_odd_numbers(capsys, value):
    line = in_process(capsys, "simulate", "xu2017", "--set", f"kp={value}", "--duration", "0.01")
    assert "kp" in line


@pytest.mark.parametrize("flag", [["--duration", "٣"], ["--duration", "1,5"], ["--max-memory", "0x10"]])
def test_number_flags_refuse_odd_numbers(capsys, flag):
    in_process(capsys, "simulate", "xu2017", *flag)


def test_dashboard_port_refuses_unicode_digits(capsys):
    in_process(capsys, "dashboard", "--port", "８０８０")


def test_long_preset_name_and_path(capsys, tmp_path):
    assert "too long" in in_process(capsys, "simulate", "x" * 251)
    assert "too long" in in_process(capsys, "simulate", str(tmp_path / ("y" * 300 + ".toml")))


def test_deeply_nested_toml(capsys, tmp_path):
    f = tmp_path / "deep.toml"
    f.write_text("system = \"bearing\"\n[params]\nkp = " + "[" * 5000 + "]" * 5000 + "\n")
    assert "nested too deeply" in in_process(capsys, "simulate", str(f))


def test_long_base_chain(capsys, tmp_path):
    for i in range(1200):
        base = f'base = "p{i + 1}"' if i < 1199 else 'base = "xu2017"'
        (tmp_path / f"p{i}.toml").write_text(base + "\n")
    assert "base chain deeper" in in_process(capsys, "simulate", str(tmp_path / "p0.toml"))


def test_description_must_be_text(capsys, tmp_path):
    f = tmp_path / "d.toml"
    f.write_text('base = "xu2017"\ndescription = [1, 2]\n')
    assert "description must be text" in in_process(capsys, "simulate", str(f))


def test_folder_named_toml(capsys, tmp_path):
    (tmp_path / "dir.toml").mkdir()
    assert "is a folder" in in_process(capsys, "simulate", str(tmp_path / "dir.toml"))


def test_unwritable_csv_is_refused_before_the_run(capsys, tmp_path, monkeypatch):
    from maglev_core.bearing import scenario

    def must_not_run(*a, **k):
        raise AssertionError("the simulation ran before the output target was checked")

    monkeypatch.setattr(scenario, "run_scenario", must_not_run)
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        if os.access(ro, os.W_OK):       # root ignores permissions: use a folder that is a file
            target = tmp_path / "file" / "out.csv"
            (tmp_path / "file").write_text("")
        else:
            target = ro / "out.csv"
        assert "cannot write" in in_process(capsys, "simulate", "xu2017", "--csv", str(target))
        assert "cannot write" in in_process(capsys, "simulate", "xu2017", "--csv", str(tmp_path / "nofolder" / "x.csv"))
        assert "is a folder" in in_process(capsys, "simulate", "xu2017", "--csv", str(tmp_path))
    finally:
        ro.chmod(0o700)


def test_memory_ceiling_refuses_huge_runs(capsys, monkeypatch):
    from maglev_core.bearing import scenario

    monkeypatch.setattr(scenario, "run_scenario", lambda *a, **k: pytest.fail("should be refused first"))
    line = in_process(capsys, "simulate", "xu2017", "--duration", "600", "--set", "sample_rate_hz=50000")
    assert "GB of memory" in line and "--duration" in line
    assert "ceiling 0.3 GB" in in_process(capsys, "simulate", "xu2017", "--duration", "60", "--max-memory", "0.3")
    monkeypatch.setenv("MAGLEV_MAX_MEMORY_GB", "0.3")
    assert "ceiling 0.3 GB" in in_process(capsys, "simulate", "xu2017", "--duration", "60")


def test_csv_write_interrupted_leaves_no_file(tmp_path, monkeypatch, capsys):
    """Ctrl-C in the middle of writing: no target, no temporary file, one line."""
    import csv as csv_module

    real_writer = csv_module.writer

    class Interrupting:
        def __init__(self, fh):
            self.w, self.n = real_writer(fh), 0

        def writerow(self, row):
            self.n += 1
            if self.n == 500:
                raise KeyboardInterrupt
            self.w.writerow(row)

    monkeypatch.setattr(cli.csv, "writer", Interrupting)
    target = tmp_path / "out.csv"
    assert cli.main(["simulate", "xu2017", "--duration", "0.1", "--csv", str(target)]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["maglev: interrupted (no partial output written)"]
    assert list(tmp_path.iterdir()) == []


def test_sigint_during_csv_write_leaves_no_file(tmp_path):
    """A real SIGINT to a real process while its CSV is being written."""
    target = tmp_path / "out.csv"
    proc = subprocess.Popen([sys.executable, "-m", "maglev_core", "simulate", "xu2017", "--duration", "20",
                             "--csv", str(target)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONPATH": str(ROOT)}, preexec_fn=sigint_default)
    try:
        polling.wait_until(lambda: list(tmp_path.glob(".out.csv.*.part")) or proc.poll() is not None, CEILING_S, 0.01)
        assert list(tmp_path.glob(".out.csv.*.part")), "the CSV write never started"
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=CEILING_S)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert err.strip().splitlines() == ["maglev: interrupted (no partial output written)"]
    assert list(tmp_path.iterdir()) == []


@pytest.fixture()
def tiny_tmpfs(tmp_path):
    mnt = tmp_path / "full"
    mnt.mkdir()
    with tmpfs(mnt, "size=256k"):
        yield mnt


def test_full_disk_leaves_no_partial_csv(tiny_tmpfs, capsys):
    target = tiny_tmpfs / "out.csv"
    line = in_process(capsys, "simulate", "xu2017", "--duration", "0.2", "--csv", str(target))
    assert "No space left" in line and "nothing was written" in line
    assert list(tiny_tmpfs.iterdir()) == []
    # an existing file stays complete: the failed write does not touch it
    target.write_text("old,complete\n")
    in_process(capsys, "simulate", "xu2017", "--duration", "0.2", "--csv", str(target))
    assert target.read_text() == "old,complete\n"
    assert [p.name for p in tiny_tmpfs.iterdir()] == ["out.csv"]


def test_busy_port_is_one_line_exit_2_quickly():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        t0 = time.monotonic()
        line = one_line_exit_2(run("dashboard", "--host", "127.0.0.1", "--port", str(port)))
        assert "busy" in line
        print(f"busy port refused in {time.monotonic() - t0:.2f} s (process start included)")
    line = one_line_exit_2(run("dashboard", "--host", "192.0.2.1", "--port", "8080"))
    assert "not on this machine" in line
    line = one_line_exit_2(run("dashboard", "--port", "65536"))
    assert "0 … 65535" in line
    line = one_line_exit_2(run("dashboard", "--allow-origin", "evil.example"))
    assert "--allow-origin" in line



def test_a_reader_that_has_left_gets_no_traceback():
    """`maglev params xu2017 | head -0`: the reader has closed the pipe, so writing the table fails
    with EPIPE. That ends the command quietly (exit 141 = 128 + SIGPIPE), with no traceback. The
    pipe's read end is closed before the command starts, so the failure is certain."""
    r, w = os.pipe()
    os.close(r)
    try:
        proc = subprocess.run([sys.executable, "-m", "maglev_core", "params", "xu2017"], stdout=w,
                              stderr=subprocess.PIPE, timeout=CEILING_S, env={**os.environ, "PYTHONPATH": str(ROOT)})
    finally:
        os.close(w)
    assert b"Traceback" not in proc.stderr and b"BrokenPipe" not in proc.stderr, proc.stderr.decode()
    assert proc.returncode == 141, (proc.returncode, proc.stderr.decode())
