"""Files that are either complete or absent: write to a temporary file beside the target,
flush it to disk, then rename it over the target (``os.replace`` is atomic on POSIX).

A failure (full disk, permission) or Ctrl-C in the middle leaves the old file, or no file,
never a half-written one; the temporary file is removed. Shared by every command that
writes output (``simulate --csv`` and the other subcommands).
"""

from __future__ import annotations

import contextlib
import os
import secrets
import tempfile
from pathlib import Path
from typing import IO, Iterator


class OutputError(OSError):
    """An output file cannot be written (one line, for users)."""


def check_writable(path: Path) -> None:
    """Refuse an output target before any work is done: its folder must exist and accept a
    new file, and the target must not be a folder."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise OutputError(f"cannot write {path}: it is a folder")
    if not folder.is_dir():
        raise OutputError(f"cannot write {path}: folder {folder} does not exist")
    if path.exists() and not os.access(path, os.W_OK):
        raise OutputError(f"cannot write {path}: permission denied")
    try:   # the real test: a temporary file in that folder
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".check", dir=folder)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
    os.close(fd)
    os.unlink(tmp)


@contextlib.contextmanager
def atomic_write(path: Path, mode: str = "w", **open_kwargs) -> Iterator[IO]:
    """``with atomic_write(p) as fh: ...`` — ``p`` appears only when the block completes.
    Raises :class:`OutputError` (one line) for an OS error; re-raises anything else
    (KeyboardInterrupt included) after removing the temporary file."""
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    tmp: str | None = None
    ok = False
    try:
        # The name is known *before* the file exists, so a Ctrl-C at any bytecode in between
        # still finds it in ``finally`` (blocking SIGINT in the main thread is not enough: the
        # kernel may hand a process-directed SIGINT to another thread, and Python raises
        # KeyboardInterrupt in the main thread at its next bytecode, e.g. inside mkstemp
        # after the file was created but before its name was returned).
        for _ in range(100):
            tmp = os.path.join(folder, f".{path.name}.{secrets.token_hex(6)}.part")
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
        os.replace(tmp, path)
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
