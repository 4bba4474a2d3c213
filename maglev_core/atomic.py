"""Files that are either complete or absent: write to a temporary file beside the target,
flush it to disk, then rename it over the target (``os.replace`` is atomic on POSIX).

A failure (full disk, permission) or Ctrl-C in the middle leaves the old file, or no file,
never a half-written one; the temporary file is removed. Shared by every command that
writes output (``simulate --csv``, ``analyze --plots``, a sweep's ``--out`` files).

**What an output path may name** (:func:`output_target`, checked before any work and again
just before the rename): a *new* path, or an existing *regular file*. A device node
(``/dev/null``, ``/dev/full``), a FIFO, a socket or a folder is refused with one line — the
rename would otherwise replace the special file itself by a plain file. A **symlink is
resolved and its target is written** (the link stays a link and points at the new
contents, as an editor saving through it would); the target must itself be a regular file
or a new path in an existing folder.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import stat
import tempfile
from pathlib import Path
from typing import IO, Iterator


class OutputError(OSError):
    """An output file cannot be written (one line, for users)."""

    def __str__(self) -> str:     # the message, never "[Errno …]" nor ": None"
        return str(self.args[0]) if self.args else "cannot write the output"


#: what an existing output target is, by its file type (all refused but a regular file)
_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
          (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISSOCK, "a socket"))


def output_target(path: Path) -> Path:
    """The file an output to ``path`` really writes: ``path`` itself, or a symlink's final
    target. Raises :class:`OutputError` if that is anything but a regular file or a new path."""
    path = Path(path)
    target = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        st = os.stat(target)
    except FileNotFoundError:
        return target                      # a new file (its folder is checked by the caller)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    if stat.S_ISREG(st.st_mode):
        return target
    kind = next((name for test, name in _KINDS if test(st.st_mode)), "not a regular file")
    via = f" (the symlink's target {target})" if target != path else ""
    raise OutputError(f"cannot write {path}: it is {kind}{via}; give a regular file or a new name")


def _folder(path: Path) -> Path:
    return path.parent if str(path.parent) else Path(".")


def _probe(folder: Path, name: str, refusal: str) -> None:
    """The real test that ``folder`` accepts a new file: create and remove a temporary one
    (``refusal``: the message's start if it does not)."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{name[:40]}.", suffix=".check", dir=folder)
    except OSError as exc:
        raise OutputError(f"{refusal}: {exc.strerror or exc}") from None
    os.close(fd)
    os.unlink(tmp)


def check_writable(path: Path) -> Path:
    """Refuse an output target before any work is done: it must be a regular file or a new
    path (:func:`output_target`), and its folder must exist and accept a new file. Returns
    the file that will be written."""
    path = Path(path)
    target = output_target(path)
    folder = _folder(target)
    if not folder.is_dir():
        raise OutputError(f"cannot write {path}: folder {folder} does not exist")
    if target.exists() and not os.access(target, os.W_OK):
        raise OutputError(f"cannot write {path}: permission denied")
    _probe(folder, target.name, f"cannot write {path}")
    return target


def check_folder(folder: Path, flag: str) -> None:
    """Refuse an output folder (``--plots DIR``) before any work: it must be a folder or a new
    path whose nearest existing parent is a folder, and accept new files. Creates nothing."""
    folder = Path(folder)
    existing = folder
    while not existing.exists():
        if existing.is_symlink():          # a dangling link: its target is not a folder
            raise OutputError(f"{flag} {folder}: {existing} is a broken symlink")
        if existing.parent == existing:
            break
        existing = existing.parent
    if not existing.is_dir():
        raise OutputError(f"{flag} {folder}: {existing} exists and is not a folder")
    where = "there" if existing == folder else f"in {existing}"
    _probe(existing, "maglev", f"{flag} {folder}: cannot create files {where}")


@contextlib.contextmanager
def atomic_write(path: Path, mode: str = "w", **open_kwargs) -> Iterator[IO]:
    """``with atomic_write(p) as fh: ...`` — ``p`` (or a symlink's target) appears only when the
    block completes. Raises :class:`OutputError` (one line) for an OS error or a special file;
    re-raises anything else (KeyboardInterrupt included) after removing the temporary file."""
    path = Path(path)
    target = output_target(path)
    folder = _folder(target)
    tmp: str | None = None
    ok = False
    try:
        # The name is known *before* the file exists, so a Ctrl-C at any bytecode in between
        # still finds it in ``finally`` (blocking SIGINT in the main thread is not enough: the
        # kernel may hand a process-directed SIGINT to another thread, and Python raises
        # KeyboardInterrupt in the main thread at its next bytecode, e.g. inside mkstemp
        # after the file was created but before its name was returned).
        for _ in range(100):
            tmp = os.path.join(folder, f".{target.name[:200]}.{secrets.token_hex(6)}.part")
            try:
                fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
                break
            except FileExistsError:
                tmp = None
            except OSError as exc:
                tmp = None
                raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
        else:
            raise OutputError(f"cannot write {path}: no free temporary name in {folder}")
        with os.fdopen(fd, mode, **open_kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        if output_target(path) != target:   # changed under us (a new symlink): write nothing
            raise OutputError(f"cannot write {path}: it changed while the output was written")
        os.replace(tmp, target)
        ok = True
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}"
                          f"{' (disk full?)' if getattr(exc, 'errno', None) == 28 else ''}; "
                          "nothing was written") from None
    finally:
        if not ok and tmp is not None:
            with contextlib.suppress(OSError):
                os.unlink(tmp)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
