"""Output paths never destroy special files (issue 20, case 2): an output is written only to a
regular file or a new path; a device node, a FIFO or a folder is refused with one line (exit 2)
before any work, and stays what it was; a symlink is resolved and its target written (the link
stays a link). Every special file here is made in a temporary folder: the machine's real
/dev/null is never touched."""

from __future__ import annotations

import os
import stat

import pytest

from maglev_core import atomic, cli


def refused(capsys, *args) -> str:
    assert cli.main(list(args)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("maglev: error: "), err
    return err[0]


@pytest.fixture()
def no_run(monkeypatch):
    """The check comes before the simulation: a refused target never runs it."""
    from maglev_core.bearing import scenario

    monkeypatch.setattr(scenario, "run_scenario", lambda *a, **k: pytest.fail("ran before the target was checked"))


def test_a_fifo_is_refused_and_stays_a_fifo(tmp_path, capsys, no_run):
    fifo = tmp_path / "out.csv"
    os.mkfifo(fifo)
    line = refused(capsys, "simulate", "xu2017", "--csv", str(fifo))
    assert "FIFO" in line and str(fifo) in line
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]      # no temporary left


def test_a_character_device_is_refused_and_stays_a_device(tmp_path, capsys, no_run):
    dev = tmp_path / "null-copy"
    try:     # a node with /dev/null's numbers, in the temporary folder (root only)
        os.mknod(dev, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    except (PermissionError, OSError):
        pytest.skip("cannot make a device node here (needs root)")
    line = refused(capsys, "simulate", "xu2017", "--csv", str(dev))
    assert "character device" in line
    st = os.lstat(dev)
    assert stat.S_ISCHR(st.st_mode) and st.st_rdev == os.makedev(1, 3)


def test_a_symlink_to_a_special_file_is_refused(tmp_path, capsys, no_run):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    link = tmp_path / "out.csv"
    link.symlink_to(fifo)
    line = refused(capsys, "simulate", "xu2017", "--csv", str(link))
    assert "FIFO" in line and "symlink's target" in line
    assert link.is_symlink() and stat.S_ISFIFO(os.lstat(fifo).st_mode)


def test_a_symlink_is_resolved_and_its_target_written(tmp_path, capsys):
    real = tmp_path / "data" / "run.csv"
    real.parent.mkdir()
    real.write_text("old\n")
    link = tmp_path / "out.csv"
    link.symlink_to(real)
    assert cli.main(["simulate", "xu2017", "--duration", "0.01", "--csv", str(link)]) == 0
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert real.read_text().startswith("# Maglev Lab")
    # a dangling link: its target is the new file
    new = tmp_path / "data" / "new.csv"
    link2 = tmp_path / "out2.csv"
    link2.symlink_to(new)
    assert cli.main(["simulate", "xu2017", "--duration", "0.01", "--csv", str(link2)]) == 0
    assert link2.is_symlink() and new.read_text().startswith("# Maglev Lab")
    assert sorted(p.name for p in real.parent.iterdir()) == ["new.csv", "run.csv"]
    capsys.readouterr()


def test_atomic_write_itself_refuses_special_files(tmp_path):
    """The rename is the one place a file is replaced: it refuses too (sweep outputs, plots)."""
    fifo = tmp_path / "points.csv"
    os.mkfifo(fifo)
    with pytest.raises(atomic.OutputError, match="FIFO"):
        with atomic.atomic_write(fifo, "w") as fh:
            fh.write("x")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    folder = tmp_path / "sub"
    folder.mkdir()
    with pytest.raises(atomic.OutputError, match="a folder"):
        with atomic.atomic_write(folder, "w") as fh:
            fh.write("x")
    assert str(atomic.OutputError("cannot write x: y")) == "cannot write x: y"   # no ': None'
