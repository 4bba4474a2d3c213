"""Files that are either complete or absent: write to a temporary file beside the target,
flush it to disk, then rename it over the target (``os.replace`` is atomic on POSIX).

A failure (full disk, permission) or Ctrl-C in the middle leaves the old file, or no file,
never a half-written one; the temporary file is removed. Shared by every command that
writes output (``simulate --csv`` and the other subcommands).
"""

from __future__ import annotations

import contextlib
import os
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
        with _sigint_deferred():   # the temporary file exists only once its name is known here
            try:
                fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=folder)
            except OSError as exc:
                raise OutputError(f"cannot write {path}: {exc.strerror or exc}") from None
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


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Hold SIGINT (Ctrl-C) for a moment: it is delivered when the block ends (main thread,
    POSIX; elsewhere a no-op)."""
    import signal
    import threading

    if not hasattr(signal, "pthread_sigmask") or threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
